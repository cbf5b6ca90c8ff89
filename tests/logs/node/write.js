// The other direction of the independent check: a log written by the MCAP project's own writer
// (@mcap/core McapWriter: chunks compressed with zstd, message indexes, statistics, summary offsets),
// its messages CDR-encoded by Foxglove's serializer (@foxglove/omgidl-serialization) against
// footfall.idl's WorkerStatus, for footfall-log to read (test Logs.ReadsALogTheMcapProjectsWriterWrote).
//
//   node write.js IDL_FILE OUT.mcap
// Prints the messages it wrote as JSON lines (bigints as strings) for the test to compare.
"use strict";
const fs = require("fs");
const { McapWriter } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageWriter } = require("@foxglove/omgidl-serialization");
const zstd = require("@foxglove/wasm-zstd");

async function main() {
  const [idlFile, out] = process.argv.slice(2);
  await zstd.isLoaded;
  const idl = fs.readFileSync(idlFile, "utf8");
  const writer = new MessageWriter("footfall::msg::WorkerStatus", parseIDL(idl));
  const chunks = [];
  let position = 0n;
  const writable = {
    position: () => position,
    write: async (buffer) => {
      chunks.push(Buffer.from(buffer));
      position += BigInt(buffer.byteLength);
    },
  };
  const mcap = new McapWriter({
    writable,
    chunkSize: 512,  // several chunks
    compressChunk: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
  });
  await mcap.start({ profile: "", library: "@mcap/core" });
  const schemaId = await mcap.registerSchema({ name: "footfall::msg::WorkerStatus", encoding: "omgidl", data: Buffer.from(idl) });
  const channelId = await mcap.registerChannel({ schemaId, topic: "footfall/worker_status", messageEncoding: "cdr", metadata: new Map([["qos.durability", "TRANSIENT_LOCAL"]]) });
  for (let i = 0; i < 20; i++) {
    const message = {
      worker_id: `node-${i}`, schema_version: 3, state: i % 5, capacity: 1, busy: i % 2, current_job_id: i % 2 ? `r/${i}` : "",
      backends: [0, 1].slice(0, i % 3), solved_count: BigInt(i), failed_count: 0n, heartbeat_seq: 10000000000000000n + BigInt(i),
      host: "h", pid: 1000 + i, started_unix_ns: 1798000000000000000n,
    };
    const t = 1798000000000000000n + BigInt(i) * 1000000n;
    await mcap.addMessage({ channelId, sequence: i, logTime: t, publishTime: t, data: writer.writeMessage(message) });
    process.stdout.write(JSON.stringify(message, (k, v) => (typeof v === "bigint" ? String(v) : v)) + "\n");
  }
  await mcap.end();
  fs.writeFileSync(out, Buffer.concat(chunks));
}

main().catch((e) => {
  process.stderr.write(`write.js: ${e && e.stack ? e.stack : e}\n`);
  process.exit(1);
});
