// Watches a live view as Foxglove does, with Foxglove's own libraries: @foxglove/ws-protocol's
// FoxgloveClient over Node's WebSocket (subprotocol foxglove.websocket.v1) subscribes to the
// channels the server advertises, protobuf messages are decoded by the schema the channel
// carries (@mcap/support's protobufFromBinaryDescriptor, as Foxglove reads a protobuf channel)
// and JSON messages are parsed.
//
// Usage: node live.mjs PORT TOPIC=COUNT [TOPIC=COUNT ...] [--timeout SECONDS]
// Waits until every TOPIC named is advertised, subscribes to them, then prints one JSON line
// {"subscribed": [topics]} and one JSON line per message received:
// {"topic", "schemaName", "encoding", "logTime" (ns, decimal string), "message" (decoded)}.
// Exits 0 once COUNT messages of every TOPIC have come, 1 with one line on stderr on a
// time-out (default 60 s), a closed connection or a message it cannot decode.
import { FoxgloveClient } from '@foxglove/ws-protocol';
import { protobufFromBinaryDescriptor } from '@mcap/support';

function decoderFor(channel) {
  if (channel.encoding === 'protobuf' && channel.schemaEncoding === 'protobuf') {
    const type = protobufFromBinaryDescriptor(Buffer.from(channel.schema, 'base64'))
      .lookupType(channel.schemaName);
    return (bytes) => type.toObject(type.decode(bytes), { defaults: true, longs: Number });
  }
  if (channel.encoding === 'json') {
    const text = new TextDecoder();
    return (bytes) => JSON.parse(text.decode(bytes));
  }
  throw new Error(`${channel.topic}: no decoder for ${channel.encoding} (${channel.schemaName})`);
}

function parseArguments(argv) {
  const wanted = new Map();
  let port;
  let timeout = 60;
  for (let i = 0; i < argv.length; i += 1) {
    if (argv[i] === '--timeout') {
      timeout = Number(argv[(i += 1)]);
    } else if (argv[i].includes('=')) {
      const [topic, count] = argv[i].split('=');
      wanted.set(topic, Number(count));
    } else {
      port = Number(argv[i]);
    }
  }
  if (!Number.isInteger(port) || wanted.size === 0) {
    throw new Error('usage: node live.mjs PORT TOPIC=COUNT [TOPIC=COUNT ...] [--timeout S]');
  }
  return { port, wanted, timeout };
}

function fail(message) {
  process.stderr.write(`live.mjs: ${message}\n`);
  process.exit(1);
}

function watch({ port, wanted, timeout }) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, ['foxglove.sdk.v1', FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const channels = new Map(); // topic -> channel
  const subscriptions = new Map(); // subscription id -> { channel, decode }
  const received = new Map([...wanted.keys()].map((topic) => [topic, 0]));
  const timer = setTimeout(() => fail(`timed out after ${timeout} s; received ${
    JSON.stringify(Object.fromEntries(received))} of ${JSON.stringify(Object.fromEntries(wanted))
  }; advertised ${JSON.stringify([...channels.keys()])}`), timeout * 1000);
  const done = () => [...wanted].every(([topic, count]) => received.get(topic) >= count);

  let finished = false;
  client.on('error', (error) => (finished ? process.exit(0) : fail(`client error: ${error}`)));
  client.on('close', () => (finished ? process.exit(0) : fail('the server closed the connection')));
  client.on('advertise', (advertised) => {
    for (const channel of advertised) channels.set(channel.topic, channel);
    if (subscriptions.size > 0 || ![...wanted.keys()].every((topic) => channels.has(topic))) {
      return;
    }
    for (const topic of wanted.keys()) {
      const channel = channels.get(topic);
      subscriptions.set(client.subscribe(channel.id), { channel, decode: decoderFor(channel) });
    }
    process.stdout.write(`${JSON.stringify({ subscribed: [...wanted.keys()] })}\n`);
  });
  client.on('message', ({ subscriptionId, timestamp, data }) => {
    const { channel, decode } = subscriptions.get(subscriptionId);
    let message;
    try {
      message = decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    } catch (error) {
      fail(`a message of ${channel.topic}: ${error.message}`);
    }
    received.set(channel.topic, received.get(channel.topic) + 1);
    process.stdout.write(`${JSON.stringify({
      topic: channel.topic, schemaName: channel.schemaName, encoding: channel.encoding,
      logTime: timestamp.toString(), message,
    })}\n`);
    if (done() && !finished) {
      finished = true; // closed with the closing handshake; then whatever the socket says ends it
      clearTimeout(timer);
      setTimeout(() => process.exit(0), 2000);
      client.close();
    }
  });
}

try {
  watch(parseArguments(process.argv.slice(2)));
} catch (error) {
  fail(error.message);
}
