// The live view's page in headless Chromium, driven over the DevTools
// protocol (Node's WebSocket; no puppeteer): loads the page of a running
// node, runs a goal from the page's goal box, waits (a bounded number of
// looks) for the goal to end, checks the DOM and the 3D canvas' pixels,
// and saves a screenshot.
//   node --experimental-websocket view_page.mjs URL GOAL SCREENSHOT.png
// With GOAL '-' it only watches: says "attached" once the page is
// connected, then each second the page's frame rate ("fps N"), until
// killed (the view's cost benchmark, tests/bench/bench_view.sh).
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const [url, goal, shot] = process.argv.slice(2);
const profile = mkdtempSync(join(tmpdir(), 'darwin-view-'));
// As root, Chromium raises its GPU process above everything else (nice
// -8), which a user's browser cannot: without CAP_SYS_NICE it runs as a
// user's would, beside the node rather than ahead of it.
const asUser = process.getuid && process.getuid() === 0 && existsSync('/usr/bin/setpriv');
const command = asUser ? ['/usr/bin/setpriv', '--bounding-set=-sys_nice', 'chromium'] : ['chromium'];
const browser = spawn(command[0], [...command.slice(1),
  '--headless=new', '--no-sandbox', '--disable-gpu-sandbox', '--no-first-run',
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--window-size=1400,860', `--user-data-dir=${profile}`,
  '--remote-debugging-port=0', 'about:blank'],
  // Its own process group: its GPU and renderer processes go with it.
  { stdio: ['ignore', 'ignore', 'pipe'], detached: true });
const fail = (why) => { console.log(`FAIL: ${why}`); finish(1); };
function finish(code) {
  try { process.kill(-browser.pid, 'SIGKILL'); } catch {}
  try { rmSync(profile, { recursive: true, force: true }); } catch {}
  process.exit(code);
}
process.on('SIGTERM', () => finish(1));
process.on('SIGINT', () => finish(1));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const endpoint = await new Promise((resolve) => {
  let err = '';
  browser.stderr.on('data', (d) => {
    err += d;
    const m = err.match(/DevTools listening on (ws:\/\/\S+)/);
    if (m) resolve(m[1]);
  });
  browser.on('exit', () => fail(`chromium ended: ${err}`));
});
const port = new URL(endpoint).port;
let pages = [];
for (let i = 0; i < 50 && !pages.length; ++i) {
  pages = (await (await fetch(`http://127.0.0.1:${port}/json/list`)).json()).filter((t) => t.type === 'page');
  if (!pages.length) await sleep(100);
}
const cdp = new WebSocket(pages[0].webSocketDebuggerUrl);
await new Promise((r) => { cdp.onopen = r; });
let seq = 0;
const waiting = new Map();
const consoleLines = [];
cdp.onmessage = (ev) => {
  const m = JSON.parse(ev.data);
  if (m.id && waiting.has(m.id)) { waiting.get(m.id)(m); waiting.delete(m.id); }
  if (m.method === 'Runtime.exceptionThrown') consoleLines.push('exception: ' + JSON.stringify(m.params.exceptionDetails).slice(0, 400));
  if (m.method === 'Runtime.consoleAPICalled') consoleLines.push(m.params.args.map((a) => a.value).join(' '));
};
const send = (method, params = {}) => new Promise((resolve) => {
  const id = ++seq;
  waiting.set(id, resolve);
  cdp.send(JSON.stringify({ id, method, params }));
});
async function evaluate(expression) {
  const r = await send('Runtime.evaluate', { expression, awaitPromise: true, returnByValue: true });
  if (r.result.exceptionDetails) fail(`page: ${JSON.stringify(r.result.exceptionDetails).slice(0, 400)}`);
  return r.result.result.value;
}

await send('Runtime.enable');
await send('Page.enable');
await send('Page.navigate', { url });
// Connected, subscribed, the console service advertised, the cell drawn.
let ready = false;
for (let i = 0; i < 100 && !ready; ++i) {
  await sleep(200);
  ready = await evaluate(`document.getElementById('status')?.dataset.state === 'open'
    && document.querySelectorAll('#services tbody tr').length > 0`);
}
if (!ready) fail(`the page never connected (status ${await evaluate("document.getElementById('status')?.textContent")}, ${await evaluate("document.querySelectorAll('#services tbody tr').length")} services): ${consoleLines.join(' | ')}`);
if (goal === '-') {
  console.log(`attached (quality ${await evaluate('document.body.dataset.quality')})`);
  for (;;) {
    await sleep(1000);
    console.log(`fps ${await evaluate('Number(document.body.dataset.fps || 0)')}`);
  }
}
await sleep(1500); // the console waits for the node's supervisor
await evaluate(`document.getElementById('goal-input').value = ${JSON.stringify(goal)};
  document.getElementById('goal-form').requestSubmit(); true`);
let state = '';
for (let i = 0; i < 1200 && state !== 'done' && state !== 'failed'; ++i) {
  await sleep(250);
  state = await evaluate(`document.getElementById('goal-state').textContent`);
}
const dom = await evaluate(`({
  state: document.getElementById('goal-state').textContent,
  text: document.getElementById('goal-text').textContent,
  steps: [...document.querySelectorAll('#steps li')].map((li) => [li.dataset.state, li.textContent]),
  plan: [...document.querySelectorAll('#plan li')].map((li) => li.textContent),
  services: [...document.querySelectorAll('#services tbody tr')].map((tr) => tr.dataset.state),
  console: document.getElementById('console').textContent.slice(-600),
  trace: document.querySelectorAll('#trace li').length,
  fps: Number(document.body.dataset.fps || 0),
})`);
console.log(JSON.stringify(dom, null, 1));
if (dom.state !== 'done') fail(`the goal ended '${dom.state}', not done`);
if (!dom.steps.length || dom.steps.some(([s]) => s !== 'ok' && s !== 'failed')) fail('steps without an outcome');
if (!dom.plan.length) fail('no plan shown');
if (dom.services.some((s) => s !== 'up')) fail('a service is not up');
if (!/done/.test(dom.console)) fail('the console did not say done');

const png = (await send('Page.captureScreenshot', { format: 'png' })).result.data;
writeFileSync(shot, Buffer.from(png, 'base64'));
// The screenshot's 3D part, by pixel statistics: not blank, the arm's
// orange and the objects' colours in it.
const stats = await evaluate(`new Promise((resolve) => {
  const img = new Image();
  img.onload = () => {
    const r = document.getElementById('canvas').getBoundingClientRect();
    const c = document.createElement('canvas');
    c.width = Math.floor(r.width); c.height = Math.floor(r.height);
    const g = c.getContext('2d');
    g.drawImage(img, r.left, r.top, r.width, r.height, 0, 0, r.width, r.height);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let orange = 0, bright = 0, n = 0; const buckets = new Set();
    for (let i = 0; i < d.length; i += 4) {
      const [R, G, B] = [d[i], d[i + 1], d[i + 2]];
      ++n;
      if (R > 150 && R - B > 90 && G > 50 && G < R - 30) ++orange;
      if (Math.max(R, G, B) > 120) ++bright;
      buckets.add((R >> 5) * 64 + (G >> 5) * 8 + (B >> 5));
    }
    resolve({ pixels: n, orange, bright, colours: buckets.size });
  };
  img.src = 'data:image/png;base64,${png}';
})`);
console.log(JSON.stringify(stats));
if (stats.orange < 300) fail(`the arm is not in the picture (${stats.orange} orange pixels)`);
if (stats.colours < 12) fail(`the picture is nearly blank (${stats.colours} colour buckets)`);
console.log('PASS: the page ran the goal to done; screenshot ' + shot);
finish(0);
