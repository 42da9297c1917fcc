// A Foxglove WebSocket client that subscribes to every channel and reads
// every message without drawing (the view's cost without a browser,
// tests/bench/bench_view.sh): says "attached", "first message" when one
// came, then each second the messages and bytes it got.
//   node --experimental-websocket fox_listen.mjs WS_URL
const ws = new WebSocket(process.argv[2], ['foxglove.websocket.v1']);
ws.binaryType = 'arraybuffer';
let messages = 0, bytes = 0;
ws.onmessage = (ev) => {
  if (typeof ev.data === 'string') {
    const m = JSON.parse(ev.data);
    if (m.op === 'advertise') {
      ws.send(JSON.stringify({ op: 'subscribe', subscriptions: m.channels.map((c) => ({ id: c.id, channelId: c.id })) }));
      console.log('attached');
    }
    return;
  }
  if (++messages === 1) console.log('first message');
  bytes += ev.data.byteLength;
  JSON.parse(new TextDecoder().decode(new Uint8Array(ev.data, 13)));
};
ws.onclose = () => process.exit(0);
setInterval(() => console.log(`messages ${messages} bytes ${bytes}`), 1000);
