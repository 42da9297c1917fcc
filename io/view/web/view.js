// darwin's live view: a Foxglove WebSocket client (foxglove.websocket.v1)
// that draws the cell's SceneUpdate with three.js and shows the goal, the
// console, the services and the traced messages (docs/view.md).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const token = params.get('token');

// -- the protocol --------------------------------------------------------------

const channels = new Map();  // channel id -> advert
const services = new Map();  // name -> service advert
const pending = new Map();   // call id -> {resolve, reject}
const handlers = {};         // topic -> function(message)
let ws = null;
let nextCall = 1;
const decoder = new TextDecoder();
const encoder = new TextEncoder();

function connect() {
  const url = `ws://${location.host}/` + (token ? `?token=${encodeURIComponent(token)}` : '');
  ws = new WebSocket(url, ['foxglove.websocket.v1']);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => setStatus('open');
  ws.onclose = () => {
    setStatus('closed');
    channels.clear();
    services.clear();
    for (const p of pending.values()) p.reject(new Error('the view closed'));
    pending.clear();
    setTimeout(connect, 1000);
  };
  ws.onmessage = (ev) => (typeof ev.data === 'string' ? onText(JSON.parse(ev.data)) : onBinary(ev.data));
}

function setStatus(s) { $('status').textContent = s; $('status').dataset.state = s; }

function onText(m) {
  if (m.op === 'serverInfo') {
    $('server').textContent = m.name;
  } else if (m.op === 'advertise') {
    const subs = [];
    for (const c of m.channels) {
      channels.set(c.id, c);
      subs.push({ id: c.id, channelId: c.id });
    }
    ws.send(JSON.stringify({ op: 'subscribe', subscriptions: subs }));
  } else if (m.op === 'advertiseServices') {
    for (const s of m.services) services.set(s.name, s);
  } else if (m.op === 'serviceCallFailure') {
    const p = pending.get(m.callId);
    if (p) { pending.delete(m.callId); p.reject(new Error(m.message)); }
  } else if (m.op === 'status') {
    appendConsole(`view: ${m.message}\n`);
  }
}

function onBinary(buf) {
  const v = new DataView(buf);
  const op = v.getUint8(0);
  if (op === 1) {
    const c = channels.get(v.getUint32(1, true));
    if (!c || !handlers[c.topic]) return;
    handlers[c.topic](JSON.parse(decoder.decode(new Uint8Array(buf, 13))));
  } else if (op === 3) {
    const call = v.getUint32(5, true);
    const elen = v.getUint32(9, true);
    const p = pending.get(call);
    if (!p) return;
    pending.delete(call);
    p.resolve(JSON.parse(decoder.decode(new Uint8Array(buf, 13 + elen))));
  }
}

function call(name, request) {
  const s = services.get(name);
  if (!s || !ws || ws.readyState !== 1) return Promise.reject(new Error(`no service ${name} yet`));
  const id = nextCall++;
  const body = encoder.encode(JSON.stringify(request));
  const buf = new Uint8Array(17 + body.length);
  const v = new DataView(buf.buffer);
  v.setUint8(0, 2);
  v.setUint32(1, s.id, true);
  v.setUint32(5, id, true);
  v.setUint32(9, 4, true);
  buf.set(encoder.encode('json'), 13);
  buf.set(body, 17);
  ws.send(buf);
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject }));
}

// -- the cell --------------------------------------------------------------------

const canvas = $('canvas');
// Software WebGL (no GPU: SwiftShader, llvmpipe) draws at half resolution
// with simple shading, so that the page leaves the CPU to the node;
// ?quality=high or ?quality=low choose.
function softwareGl() {
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
  const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : '';
  return /swiftshader|llvmpipe|software/i.test(name);
}
const low = params.get('quality') ? params.get('quality') === 'low' : softwareGl();
const renderer = new THREE.WebGLRenderer({ canvas, antialias: !low, preserveDrawingBuffer: true });
renderer.setPixelRatio(low ? 0.5 : window.devicePixelRatio);
document.body.dataset.quality = low ? 'low' : 'high';
if (low) $('fps').title = 'software WebGL: half resolution, at most 10 frames a second (?quality=high)';
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x2b2e33);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
camera.up.set(0, 0, 1);
camera.position.set(-0.5, -1.3, 1.1);
const controls = new OrbitControls(camera, canvas);
controls.target.set(0.55, 0, 0.1);
controls.update();
scene.add(new THREE.AmbientLight(0xffffff, 0.55));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(0.6, -0.8, 2);
scene.add(sun);
scene.add(new THREE.AxesHelper(0.15));

const unitBox = new THREE.BoxGeometry(1, 1, 1);
const unitBall = new THREE.SphereGeometry(0.5, 16, 12);
const unitRod = new THREE.CylinderGeometry(0.5, 0.5, 1, 20).rotateX(Math.PI / 2); // along z
const entities = new Map(); // id -> {group, kinds: {cubes: [], ...}}
let toolPosition = null;
// Drawn when something changed (an update, the user's camera), not at
// every animation frame: a goal's 30 updates a second, nothing at rest.
let dirty = true;
function changed() { dirty = true; ask(); }

function colourOf(c) { return new THREE.Color(c.r, c.g, c.b); }

function place(obj, pose) {
  obj.position.set(pose.position.x, pose.position.y, pose.position.z);
  const q = pose.orientation;
  obj.quaternion.set(q.x, q.y, q.z, q.w);
}

function meshes(e, kind, n, make) {
  const list = e.kinds[kind] || (e.kinds[kind] = []);
  while (list.length < n) { const m = make(); list.push(m); e.group.add(m); }
  while (list.length > n) { const m = list.pop(); e.group.remove(m); m.geometry !== unitBox && m.geometry !== unitBall && m.geometry !== unitRod && m.geometry.dispose(); }
  return list;
}

const solid = (geom) => () => new THREE.Mesh(geom,
  low ? new THREE.MeshLambertMaterial() : new THREE.MeshStandardMaterial({ roughness: 0.7 }));

function textSprite(text, colour) {
  const c = document.createElement('canvas');
  c.width = 256; c.height = 48;
  const g = c.getContext('2d');
  g.font = '28px sans-serif';
  g.fillStyle = `rgb(${colour.r * 255},${colour.g * 255},${colour.b * 255})`;
  g.fillText(text, 4, 34);
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false }));
  s.scale.set(0.12, 0.0225, 1);
  s.userData.text = text;
  return s;
}

function drawEntity(d) {
  let e = entities.get(d.id);
  if (!e) {
    e = { group: new THREE.Group(), kinds: {} };
    e.group.name = d.id;
    entities.set(d.id, e);
    scene.add(e.group);
  }
  e.group.visible = !d.id.startsWith('seen/') || $('show-seen').checked;
  meshes(e, 'cubes', d.cubes.length, solid(unitBox)).forEach((m, i) => {
    const c = d.cubes[i];
    place(m, c.pose); m.scale.set(c.size.x, c.size.y, c.size.z); m.material.color = colourOf(c.color);
  });
  meshes(e, 'spheres', d.spheres.length, solid(unitBall)).forEach((m, i) => {
    const c = d.spheres[i];
    place(m, c.pose); m.scale.set(c.size.x, c.size.y, c.size.z); m.material.color = colourOf(c.color);
  });
  meshes(e, 'cylinders', d.cylinders.length, solid(unitRod)).forEach((m, i) => {
    const c = d.cylinders[i];
    place(m, c.pose); m.scale.set(c.size.x, c.size.y, c.size.z); m.material.color = colourOf(c.color);
  });
  const lines = meshes(e, 'lines', d.lines.length,
    () => new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial()));
  lines.forEach((m, i) => {
    const l = d.lines[i];
    const pts = l.points.flatMap((p) => [p.x, p.y, p.z]);
    m.geometry.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    m.geometry.computeBoundingSphere();
    place(m, l.pose); m.material.color = colourOf(l.color);
  });
  const texts = e.kinds.texts || (e.kinds.texts = []);
  d.texts.forEach((t, i) => {
    if (!texts[i] || texts[i].userData.text !== t.text) {
      if (texts[i]) e.group.remove(texts[i]);
      texts[i] = textSprite(t.text, t.color);
      e.group.add(texts[i]);
    }
    place(texts[i], t.pose);
    texts[i].position.z += 0.03;
  });
  while (texts.length > d.texts.length) e.group.remove(texts.pop());
}

let lastShown = '';
handlers['/scene'] = (u) => {
  // The same cell again (sent once a second for pages that join): nothing
  // to draw.
  const shown = JSON.stringify(u.entities.map((e) => [e.id, e.cubes, e.spheres, e.cylinders, e.lines, e.texts]));
  if (shown === lastShown) return;
  lastShown = shown;
  changed();
  const seen = new Set();
  for (const d of u.entities) { drawEntity(d); seen.add(d.id); }
  // Each update is the whole cell: what it no longer has goes.
  for (const [id, e] of entities) if (!seen.has(id)) { scene.remove(e.group); entities.delete(id); }
  for (const id of u.deletions || []) {
    const e = entities.get(id.id || id);
    if (e) { scene.remove(e.group); entities.delete(id.id || id); }
  }
};

handlers['/tf'] = (m) => {
  for (const t of m.transforms)
    if (t.child_frame_id === 'tool') toolPosition = new THREE.Vector3(t.translation.x, t.translation.y, t.translation.z);
};

controls.addEventListener('change', changed);
window.addEventListener('resize', changed);
$('follow').onchange = changed;
$('show-seen').onchange = () => {
  changed();
  for (const [id, e] of entities) if (id.startsWith('seen/')) e.group.visible = $('show-seen').checked;
};

// Frames are asked for when something changed, and drawn at most 30 times
// a second (10 with software WebGL): nothing runs while the cell rests.
let frames = 0, lastDraw = 0, asked = false;
function ask() {
  if (!asked) { asked = true; requestAnimationFrame(frame); }
}
function frame() {
  asked = false;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
    dirty = true;
  }
  if ($('follow').checked && toolPosition && controls.target.distanceTo(toolPosition) > 1e-4) {
    controls.target.lerp(toolPosition, 0.1);
    controls.update();
    dirty = true;
  }
  if (!dirty) return;
  const t = performance.now();
  if (t - lastDraw < (low ? 95 : 30)) { ask(); return; }
  lastDraw = t;
  dirty = false;
  renderer.render(scene, camera);
  ++frames;
  if ($('follow').checked) ask();
}
setInterval(() => {
  const text = `${frames} fps`;
  if ($('fps').textContent !== text) $('fps').textContent = text;
  document.body.dataset.fps = String(frames);
  frames = 0;
}, 1000);
ask();

// -- the goal ----------------------------------------------------------------------

function list(el, items, render) {
  el.replaceChildren(...items.map((x) => { const li = document.createElement('li'); render(li, x); return li; }));
}

handlers['/darwin/goal'] = (g) => {
  $('goal-state').textContent = g.state;
  $('goal-state').dataset.state = g.state;
  $('goal-text').textContent = g.goal ? `goal ${g.goal}: ${g.text}` +
    (g.replans ? `, ${g.replans} replans` : '') + (g.explorations ? `, ${g.explorations} explorations` : '') : '';
  list($('plan'), g.plan, (li, p) => { li.textContent = 'plan ' + p; });
  list($('steps'), g.steps, (li, s) => {
    li.textContent = s.text; li.dataset.state = s.state; li.style.marginLeft = `${s.depth}em`;
  });
  list($('events'), g.events.slice(-8), (li, e) => { li.textContent = e; });
  $('prompt').hidden = g.state !== 'asking';
  $('prompt-text').textContent = g.prompt;
  $('help-answers').hidden = g.prompt_kind !== 'help';
  $('reward-answers').hidden = g.prompt_kind !== 'reward';
};

function run(line) {
  appendConsole(`> ${line}\n`);
  return call('/console', { line }).catch((e) => appendConsole(`error: ${e.message}\n`));
}

$('goal-form').onsubmit = (ev) => {
  ev.preventDefault();
  const line = $('goal-input').value.trim();
  if (line) run(line);
};
$('stop').onclick = () => run('stop');
for (const b of document.querySelectorAll('[data-answer]')) b.onclick = () => run(b.dataset.answer);
$('reward-send').onclick = () => run(`answer ${$('reward').value.trim()}`);

// -- the console, services, memory, messages ------------------------------------------

const consoleEl = $('console');
function appendConsole(text) {
  consoleEl.textContent = (consoleEl.textContent + text).split('\n').slice(-400).join('\n');
  consoleEl.scrollTop = consoleEl.scrollHeight;
}
handlers['/darwin/console'] = (m) => appendConsole(m.text);
$('console-form').onsubmit = (ev) => {
  ev.preventDefault();
  const line = $('console-input').value.trim();
  $('console-input').value = '';
  if (line) run(line);
};

handlers['/darwin/services'] = (r) => {
  const body = $('services').tBodies[0];
  // The other nodes' services, in their link's state (up, lost, ...).
  const remote = (r.peers || []).flatMap((p) => p.services.map((name) => ({
    node: p.node, name, state: p.state === 'up' ? 'up' : p.state, restarts: `${p.losses} losses`,
    last_failure: p.reason })));
  body.replaceChildren(...[...(r.services || []), ...remote].map((s) => {
    const tr = document.createElement('tr');
    tr.dataset.state = s.state;
    for (const x of [s.node, s.name, s.state, s.restarts]) {
      const td = document.createElement('td'); td.textContent = String(x); tr.append(td);
    }
    if (s.last_failure) tr.title = s.last_failure;
    return tr;
  }));
};

handlers['/darwin/memory'] = (m) => {
  $('memory').textContent = `memory: ${m.episodes} episodes, ${m.detail.recalls} recalls, ` +
    `connectivity ${(100 * m.detail.connectivity_density).toFixed(1)} %`;
};

const traced = [];
let traceDirty = false;
const traceMax = Number(params.get('trace_lines') || 200);
handlers['/darwin/trace'] = (r) => {
  if ($('trace-link').hidden) {
    // The node traces: its trace so far, for Perfetto (ui.perfetto.dev).
    $('trace-link').href = '/trace/perfetto.json' + (token ? `?token=${encodeURIComponent(token)}` : '');
    $('trace-link').download = 'darwin-trace.json';
    $('trace-link').title = 'the trace so far as Chrome trace JSON: open it in ui.perfetto.dev';
    $('trace-link').hidden = false;
  }
  traced.push(r);
  if (traced.length > traceMax) traced.shift();
  traceDirty = true;
};
setInterval(() => {
  if (!traceDirty) return;
  traceDirty = false;
  const f = $('trace-filter').value.trim();
  const shown = traced.filter((r) => !f || [r.from, r.to, r.type].some((x) => (x || '').includes(f)));
  list($('trace'), shown.slice(-60), (li, r) => {
    li.textContent = `${r.from || '?'} -> ${r.to} ${r.kind} ${r.type} ${r.content || ''}`;
  });
}, 200);
$('trace-filter').oninput = () => { traceDirty = true; };

// -- a replay (darwin view --replay): the timeline ---------------------------------

let replay = null, scrubbing = false;
handlers['/darwin/replay'] = (r) => {
  replay = r;
  $('replay').hidden = false;
  $('replay-play').textContent = r.playing ? 'pause' : 'play';
  const span = Math.max(1, r.end_ns - r.start_ns);
  if (!scrubbing) $('replay-time').value = String(Math.round((1000 * (r.now_ns - r.start_ns)) / span));
  $('replay-at').textContent = `${((r.now_ns - r.start_ns) / 1e9).toFixed(1)} / ${(span / 1e9).toFixed(1)} s`;
};
$('replay-time').oninput = () => { scrubbing = true; };
$('replay-time').onchange = () => {
  scrubbing = false;
  if (!replay) return;
  const t = replay.start_ns + ((replay.end_ns - replay.start_ns) * Number($('replay-time').value)) / 1000;
  call('/replay', { seek: Math.round(t) }).catch((e) => appendConsole(`error: ${e.message}\n`));
};
$('replay-play').onclick = () => {
  if (replay) call('/replay', { play: !replay.playing }).catch((e) => appendConsole(`error: ${e.message}\n`));
};

connect();
