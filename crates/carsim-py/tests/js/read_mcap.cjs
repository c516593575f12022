// Reads a carsim recording with @mcap/core, the reader Foxglove uses, twice: through its
// indexes (McapIndexedReader: summary, chunk and message indexes) and front to back
// (McapStreamReader). Decodes JSON messages and, with the recorded protobuf schemas,
// Foxglove's. Prints what it found as JSON for the Python test to check; given a topic as well,
// every message of that topic too (as `every`).
"use strict";
const fs = require("node:fs/promises");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers, protobufFromBinaryDescriptor } = require("@mcap/support");

async function main(path, everyTopic) {
  const decompressHandlers = await loadDecompressHandlers();
  const handle = await fs.open(path, "r");
  const size = (await handle.stat()).size;
  const readable = {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      await handle.read(buffer, 0, buffer.length, Number(offset));
      return buffer;
    },
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const decoders = new Map();
  for (const [id, channel] of indexed.channelsById) {
    const schema = indexed.schemasById.get(channel.schemaId);
    if (channel.messageEncoding === "protobuf") {
      const type = protobufFromBinaryDescriptor(schema.data).lookupType(schema.name);
      decoders.set(id, (data) => type.toObject(type.decode(data), { longs: Number, defaults: true }));
    } else if (channel.messageEncoding === "json") {
      const text = new TextDecoder();
      decoders.set(id, (data) => JSON.parse(text.decode(data)));
    }
  }
  const topics = {};
  const every = [];
  let lastLogTime = -1n;
  let ordered = true;
  for await (const message of indexed.readMessages()) {
    const channel = indexed.channelsById.get(message.channelId);
    const entry = (topics[channel.topic] ??= { count: 0, schema: "", first: null, last: null });
    entry.count += 1;
    entry.schema = indexed.schemasById.get(channel.schemaId).name;
    const decoded = decoders.get(message.channelId)(message.data);
    if (entry.first === null) entry.first = decoded;
    if (channel.topic === everyTopic) every.push(decoded);
    entry.last = decoded;
    if (message.logTime < lastLogTime) ordered = false;
    lastLogTime = message.logTime;
  }
  // Front to back, as a stream: every record parses and the message count agrees.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(await fs.readFile(path));
  let streamed = 0;
  let footer = false;
  for (let record; (record = stream.nextRecord()); ) {
    if (record.type === "Message") streamed += 1;
    if (record.type === "Footer") footer = true;
  }
  await handle.close();
  const scene = topics["/scene"]?.first;
  if (scene) {
    // Only counts of the track's geometry: its points would be megabytes of JSON.
    for (const entity of scene.entities) {
      entity.triangles = entity.triangles.map((t) => ({ points: t.points.length, indices: t.indices.length }));
    }
  }
  const statistics = indexed.statistics;
  console.log(JSON.stringify({
    topics,
    ordered,
    streamed,
    footer,
    done: stream.done(),
    messageCount: Number(statistics.messageCount),
    chunks: indexed.chunkIndexes.length,
    every,
  }));
}

main(process.argv[2], process.argv[3]).catch((error) => {
  console.error(String(error && error.stack || error));
  process.exit(1);
});
