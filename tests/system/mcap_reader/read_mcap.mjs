// The independent reader of the gateway's MCAP files (tests/system/mcap_test.py): Foxglove's own
// libraries from npm, not our code. @mcap/core reads FILE twice, by its summary and index
// (McapIndexedReader, every CRC checked) and from its start (McapStreamReader); fzstd
// decompresses the chunks; @foxglove/omgidl-parser and -serialization decode every message's CDR
// with the OMG IDL schema the file carries, as Foxglove does. Prints one JSON object: schemas,
// channels, the statistics record, messages per topic by each reader, and per topic the decoded
// fields the test compares with the run's own outputs (topics: the indexed pass's, stream_topics:
// the streaming pass's). --stream-only: the streaming pass alone,
// for a file whose writer was killed (no summary; the closed chunks are whole).
//   node read_mcap.mjs FILE [--stream-only]
import { open, readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress } from "fzstd";

const decompressHandlers = {
  zstd: (buffer, size) => {
    const out = decompress(buffer, new Uint8Array(Number(size)));
    if (out.byteLength !== Number(size)) throw new Error(`zstd chunk: ${out.byteLength} bytes, expected ${size}`);
    return out;
  },
};

async function fileReadable(path) {
  const handle = await open(path, "r");
  const { size } = await handle.stat();
  return {
    handle,
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      const { bytesRead } = await handle.read(buffer, 0, Number(length), Number(offset));
      if (bytesRead !== Number(length)) throw new Error(`short read at ${offset}`);
      return buffer;
    },
  };
}

// What the test compares, per topic: vessel ids seen, and each vessel's newest sample (by seq).
function summarise(topic, message, decoded, perTopic) {
  const entry = (perTopic[topic] ??= { decoded: 0, vessels: {}, last: {}, first_log_time_ns: null, last_log_time_ns: null });
  entry.decoded += 1;
  entry.first_log_time_ns ??= message.logTime.toString();
  entry.last_log_time_ns = message.logTime.toString();
  const key = decoded.vessel_id ?? 0;
  entry.vessels[key] = (entry.vessels[key] ?? 0) + 1;
  const plain = {};
  for (const [k, v] of Object.entries(decoded)) {
    if (typeof v === "bigint") plain[k] = v.toString();
    else if (ArrayBuffer.isView(v)) plain[k] = Array.from(v);
    else if (typeof v !== "object") plain[k] = v;
  }
  const held = entry.last[key];
  if (held === undefined || held.seq === undefined || BigInt(plain.seq ?? 0) >= BigInt(held.seq)) entry.last[key] = plain;
}

async function readIndexed(path, result) {
  const readable = await fileReadable(path);
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  for (const [id, s] of reader.schemasById) {
    result.schemas.push({ id, name: s.name, encoding: s.encoding, bytes: s.data.byteLength });
  }
  const decoders = new Map();
  for (const [id, c] of reader.channelsById) {
    result.channels.push({ id, topic: c.topic, schema_id: c.schemaId, message_encoding: c.messageEncoding,
                           metadata: Object.fromEntries(c.metadata) });
    const schema = reader.schemasById.get(c.schemaId);
    const definitions = parseIDL(new TextDecoder().decode(schema.data));
    decoders.set(id, { topic: c.topic, reader: new MessageReader(schema.name, definitions) });
  }
  const stats = reader.statistics;
  result.statistics = {
    message_count: Number(stats.messageCount), chunk_count: stats.chunkCount,
    channel_message_counts: Object.fromEntries([...stats.channelMessageCounts].map(([k, v]) => [k, Number(v)])),
  };
  result.chunk_indexes = reader.chunkIndexes.length;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const d = decoders.get(message.channelId);
    result.indexed[d.topic] = (result.indexed[d.topic] ?? 0) + 1;
    summarise(d.topic, message, d.reader.readMessage(message.data), result.topics);
  }
  await readable.handle.close();
}

async function readStream(path, result) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(await readFile(path));
  const schemas = new Map();
  const decoders = new Map();
  let record;
  while ((record = reader.nextRecord()) != undefined) {
    result.stream_records[record.type] = (result.stream_records[record.type] ?? 0) + 1;
    if (record.type === "Schema") schemas.set(record.id, record);
    if (record.type === "Channel" && !decoders.has(record.id)) {
      const schema = schemas.get(record.schemaId);
      const definitions = parseIDL(new TextDecoder().decode(schema.data));
      decoders.set(record.id, { topic: record.topic, reader: new MessageReader(schema.name, definitions) });
    }
    if (record.type === "Message") {
      const d = decoders.get(record.channelId);
      result.stream[d.topic] = (result.stream[d.topic] ?? 0) + 1;
      summarise(d.topic, record, d.reader.readMessage(record.data), result.stream_topics);
    }
  }
  result.stream_done = reader.done();
}

const path = process.argv[2];
const streamOnly = process.argv.includes("--stream-only");  // a file whose writer died: no summary
const result = { file: path, schemas: [], channels: [], statistics: null, chunk_indexes: 0,
                 indexed: {}, stream: {}, stream_records: {}, stream_done: false, topics: {}, stream_topics: {} };
if (!streamOnly) await readIndexed(path, result);
await readStream(path, result);
process.stdout.write(JSON.stringify(result, null, 1) + "\n");
