// Independent check of an MCAP log written by Footfall (docs/logs.md): read it with @mcap/core (the
// MCAP project's TypeScript reader), decode every message against the schema stored in the file with
// Foxglove's own OMG IDL parser and CDR deserializer (@foxglove/omgidl-parser, -serialization), and,
// given `footfall-log cat` output of the same file, compare every decoded message member by member;
// JSON messages of a foxglove.* schema (footfall-log export --scene) must conform to Foxglove's own
// JSON Schema of that type (@foxglove/schemas).
//
//   node check.js FILE.mcap [CAT.jsonl]
// Prints one JSON summary line; exit code 0 if every check passed, 1 otherwise (the reason on stderr).
"use strict";
const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const zstd = require("@foxglove/wasm-zstd");
const foxgloveSchemas = require("@foxglove/schemas/jsonschema");

function fail(why) {
  process.stderr.write(`check.js: ${why}\n`);
  process.exit(1);
}

// enumerator name -> value, from the parsed IDL (enums parse as modules of uint32 constants).
function enumerators(defs) {
  const out = new Map();
  for (const d of defs)
    for (const c of d.definitions || [])
      if (c.isConstant && c.type === "uint32" && d.aggregatedKind === "module" && /^[A-Z0-9_]+$/.test(c.name))
        out.set(c.name, c.value);
  return out;
}

// A JSON message against Foxglove's own JSON Schema of its type (@foxglove/schemas): every member the
// schema names is there with its JSON type, no other member, enums among their constants, bounds kept.
function conforms(value, schema, path) {
  if (schema.oneOf) {
    if (!schema.oneOf.some((o) => o.const === value)) fail(`${path}: ${JSON.stringify(value)} is none of ${schema.title}`);
    return;
  }
  const type = Array.isArray(value) ? "array" : value === null ? "null" : typeof value;
  const want = schema.type;
  const ok = want === type || (want === "integer" && Number.isInteger(value)) || (want === "number" && type === "number");
  if (!ok) fail(`${path}: a ${type}, the schema wants ${want}`);
  if (schema.minimum !== undefined && value < schema.minimum) fail(`${path}: ${value} < ${schema.minimum}`);
  if (schema.maximum !== undefined && value > schema.maximum) fail(`${path}: ${value} > ${schema.maximum}`);
  if (want === "array") value.forEach((v, i) => conforms(v, schema.items, `${path}[${i}]`));
  if (want === "object") {
    for (const k of Object.keys(schema.properties)) {
      if (!(k in value)) fail(`${path}: no member ${k}`);
      conforms(value[k], schema.properties[k], `${path}.${k}`);
    }
    for (const k of Object.keys(value)) if (!(k in schema.properties)) fail(`${path}: member ${k} is not in ${schema.title}`);
  }
}

// Node's value (numbers, bigints, enum values) against footfall-log cat's JSON value.
function same(node, cpp, enums, path) {
  if (typeof node === "bigint") return String(node) === String(cpp) || fail(`${path}: ${node} != ${cpp}`);
  if (typeof node === "number" && typeof cpp === "string")
    return enums.get(cpp) === node || fail(`${path}: enum ${node} != ${cpp}`);
  if (typeof node === "number" && cpp === null) return !Number.isFinite(node) || fail(`${path}: ${node} != null`);
  if (typeof node === "number") {
    const ok = node === cpp || Math.abs(node - cpp) <= 1e-6 * Math.max(1, Math.abs(node));  // float32 printing
    return ok || fail(`${path}: ${node} != ${cpp}`);
  }
  if (Array.isArray(node) || ArrayBuffer.isView(node)) {
    const a = Array.from(node);
    if (!Array.isArray(cpp) || a.length !== cpp.length) fail(`${path}: arrays of different lengths`);
    a.forEach((v, i) => same(v, cpp[i], enums, `${path}[${i}]`));
    return true;
  }
  if (node !== null && typeof node === "object") {
    for (const k of Object.keys(node)) same(node[k], cpp[k], enums, `${path}.${k}`);
    if (Object.keys(node).length !== Object.keys(cpp).length) fail(`${path}: members differ`);
    return true;
  }
  return node === cpp || fail(`${path}: ${JSON.stringify(node)} != ${JSON.stringify(cpp)}`);
}

async function main() {
  const [file, catFile] = process.argv.slice(2);
  if (!file) fail("usage: node check.js FILE.mcap [CAT.jsonl]");
  await zstd.isLoaded;
  const decompressHandlers = { zstd: (buffer, size) => zstd.decompress(buffer, Number(size)) };
  const bytes = fs.readFileSync(file);

  // 1. Linear read of every record, CRCs checked (chunks, data section, summary).
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map(), channels = new Map(), messages = [];
  let footer = false;
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Schema") schemas.set(r.id, r);
    else if (r.type === "Channel") channels.set(r.id, r);
    else if (r.type === "Message") messages.push(r);
    else if (r.type === "Footer") footer = true;
  }
  if (!stream.done()) fail(`${file}: the stream reader stopped before the end (${stream.bytesRemaining()} bytes left)`);
  if (!footer) fail(`${file}: no footer`);

  // 2. The summary and indexes: the indexed reader finds the same messages.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  let viaIndex = 0;
  for await (const m of indexed.readMessages({ validateCrcs: true })) viaIndex++;  // eslint-disable-line no-unused-vars
  if (viaIndex !== messages.length) fail(`indexed reader: ${viaIndex} messages, stream reader ${messages.length}`);
  if (!indexed.statistics || Number(indexed.statistics.messageCount) !== messages.length)
    fail(`statistics: message count ${indexed.statistics && indexed.statistics.messageCount}, found ${messages.length}`);

  // 3. Every message decodes against its schema (Foxglove's parser and deserializer).
  const readers = new Map(), enumsBySchema = new Map();
  const decoded = [];
  for (const m of messages) {
    const channel = channels.get(m.channelId);
    const schema = schemas.get(channel.schemaId);
    let value;
    if (channel.messageEncoding === "cdr") {
      if (!schema || schema.encoding !== "omgidl") fail(`channel ${channel.topic}: cdr without an omgidl schema`);
      if (!readers.has(schema.id)) {
        const defs = parseIDL(new TextDecoder().decode(schema.data));
        readers.set(schema.id, new MessageReader(schema.name, defs));
        enumsBySchema.set(schema.id, enumerators(defs));
      }
      value = readers.get(schema.id).readMessage(m.data);
    } else if (channel.messageEncoding === "json") {
      value = JSON.parse(new TextDecoder().decode(m.data));
      const official = schema && schema.name.startsWith("foxglove.") && foxgloveSchemas[schema.name.slice(9)];
      if (schema && schema.name.startsWith("foxglove.") && !official) fail(`${channel.topic}: no Foxglove schema ${schema.name}`);
      if (official) conforms(value, official, `${channel.topic}#${m.sequence}`);
    } else {
      fail(`channel ${channel.topic}: message encoding ${channel.messageEncoding}`);
    }
    decoded.push({ topic: channel.topic, sequence: m.sequence, schema: schema && schema.id, value });
  }

  // 4. The same content as footfall-log cat's decoding, message by message.
  let compared = 0;
  if (catFile) {
    // Integers of 16 digits or more (ns times) stay strings: a JavaScript number would round them.
    const exact = (l) => l.replace(/([:\[,])(\d{16,})(?=[,\]}])/g, '$1"$2"');
    const lines = fs.readFileSync(catFile, "utf8").split("\n").filter((l) => l.length > 0).map((l) => JSON.parse(exact(l)));
    if (lines.length !== decoded.length) fail(`footfall-log cat printed ${lines.length} messages, @mcap/core read ${decoded.length}`);
    lines.forEach((line, i) => {
      const d = decoded[i];
      if (line.topic !== d.topic || line.sequence !== d.sequence) fail(`message ${i}: ${line.topic}#${line.sequence} != ${d.topic}#${d.sequence}`);
      same(d.value, line.message, enumsBySchema.get(d.schema) || new Map(), `${d.topic}#${d.sequence}`);
      compared++;
    });
  }
  const perTopic = {};
  for (const d of decoded) perTopic[d.topic] = (perTopic[d.topic] || 0) + 1;
  process.stdout.write(JSON.stringify({ file, messages: messages.length, viaIndex, compared, perTopic }) + "\n");
}

main().catch((e) => fail(e && e.stack ? e.stack : String(e)));
