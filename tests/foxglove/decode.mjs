// Reads an MCAP recording and decodes every message as Foxglove does, with Foxglove's own
// libraries: @mcap/core's indexed reader (chunks decompressed by @mcap/support), and for each
// ros2msg/cdr channel `parse(schema, {ros2: true})` (@foxglove/rosmsg) feeding a
// MessageReader (@foxglove/rosmsg2-serialization), as Foxglove's MCAP data source does.
//
// Usage: node decode.mjs RECORDING.mcap
// Prints one JSON object: messages decoded per topic, every /tf transform (stamp, parent,
// child), the frame and stamp of every PointCloud2, and the frames of the poses and markers. Exits 1 with one line on the first
// schema or message it cannot decode.
import { open } from 'node:fs/promises';

import { parse } from '@foxglove/rosmsg';
import { MessageReader } from '@foxglove/rosmsg2-serialization';
import { McapIndexedReader } from '@mcap/core';
import { FileHandleReadable } from '@mcap/nodejs';
import { loadDecompressHandlers } from '@mcap/support';

const stampNs = (stamp) => (BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nanosec)).toString();

function readerFor(channel, schema, path) {
  if (channel.messageEncoding !== 'cdr' || schema?.encoding !== 'ros2msg') {
    throw new Error(`${path}: ${channel.topic} is not a ros2msg/cdr channel`);
  }
  try {
    return new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true }));
  } catch (error) {
    throw new Error(`${path}: schema ${schema.name} of ${channel.topic}: ${error.message}`);
  }
}

async function main(path) {
  const handle = await open(path, 'r');
  try {
    const reader = await McapIndexedReader.Initialize({
      readable: new FileHandleReadable(handle),
      decompressHandlers: await loadDecompressHandlers(),
    });
    const readers = new Map();
    for (const channel of reader.channelsById.values()) {
      readers.set(channel.id, readerFor(channel, reader.schemasById.get(channel.schemaId), path));
    }
    const counts = {};
    const transforms = [];
    const clouds = [];
    const frames = {};
    const seeFrame = (topic, frame) => {
      frames[topic] = [...new Set([...(frames[topic] ?? []), frame])];
    };
    for await (const message of reader.readMessages()) {
      const channel = reader.channelsById.get(message.channelId);
      const schema = reader.schemasById.get(channel.schemaId);
      let decoded;
      try {
        decoded = readers.get(message.channelId).readMessage(message.data);
      } catch (error) {
        throw new Error(`${path}: a message of ${channel.topic}: ${error.message}`);
      }
      counts[channel.topic] = (counts[channel.topic] ?? 0) + 1;
      if (schema.name === 'tf2_msgs/msg/TFMessage') {
        for (const t of decoded.transforms) {
          transforms.push([stampNs(t.header.stamp), t.header.frame_id, t.child_frame_id]);
        }
      } else if (schema.name === 'sensor_msgs/msg/PointCloud2') {
        clouds.push([channel.topic, stampNs(decoded.header.stamp), decoded.header.frame_id]);
      } else if (schema.name === 'geometry_msgs/msg/PoseArray') {
        seeFrame(channel.topic, decoded.header.frame_id);
      } else if (schema.name === 'visualization_msgs/msg/MarkerArray') {
        decoded.markers.forEach((marker) => seeFrame(channel.topic, marker.header.frame_id));
      }
    }
    process.stdout.write(JSON.stringify({ counts, transforms, clouds, frames }) + '\n');
  } finally {
    await handle.close();
  }
}

main(process.argv[2]).catch((error) => {
  process.stderr.write(`decode.mjs: ${error.message}\n`);
  process.exit(1);
});
