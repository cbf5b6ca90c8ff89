// The MCAP writer and reader, the OMG IDL + CDR decoder and the re-solve, without DDS traffic.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <zstd.h>

#include "footfall/idl/footfallPubSubTypes.h"
#include "footfall/logs/log_view.h"
#include "footfall/logs/mcap.h"
#include "footfall/logs/omgidl.h"
#include "footfall/logs/raw_topic.h"
#include "footfall/logs/resolve.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace footfall::logs;

namespace {

fs::path TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path d = fs::temp_directory_path() / (std::string("footfall_mcap_") + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// A sample serialized by the generated type, as a Fast DDS writer puts it on the wire.
template <class PubSubType, class T>
std::string Cdr(const T& sample) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<T*>(&sample))());
  EXPECT_TRUE(type.serialize(const_cast<T*>(&sample), &payload));
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

msg::Job SomeJob(const std::string& id) {
  msg::Job j;
  j.job_id(id);
  j.schema_version(msg::CURRENT_SCHEMA_VERSION);
  j.request_id("r-1");
  j.variant_index(3);
  j.worker_id("w1");
  j.attempt(1);
  j.problem_yaml("model: bouncing_ball\n");
  j.strategy(msg::STRATEGY_ALM);
  j.backend(msg::BACKEND_NLOPT);
  j.warm_start_json("");
  j.seed(7);
  j.time_budget_s(2.5);
  j.assigned_unix_ns(1234567890123456789ull);
  return j;
}

/// A log of `n` messages on two channels, chunks of ~`chunk` bytes.
void WriteLog(const fs::path& path, const std::string& compression, int n, uint64_t chunk = 1 << 20) {
  McapWriter w(path.string(), {.compression = compression, .chunk_size = chunk});
  const uint16_t schema = w.AddSchema("footfall::msg::Job", "omgidl", FootfallIdlText());
  const uint16_t a = w.AddChannel(schema, "footfall/job", "cdr", {{"qos.durability", "TRANSIENT_LOCAL"}});
  const uint16_t b = w.AddChannel(schema, "footfall/job_copy", "cdr", {});
  for (int i = 0; i < n; ++i)
    w.Write(i % 3 == 0 ? b : a, 1000000000ull + i * 1000, 999 + i, Cdr<msg::JobPubSubType>(SomeJob("r-1/" + std::to_string(i))));
  w.Close();
}

}  // namespace

TEST(Mcap, RoundTripWithAndWithoutZstd) {
  const fs::path dir = TempDir();
  for (const std::string compression : {"", "zstd"}) {
    const fs::path file = dir / ("log" + compression + ".mcap");
    WriteLog(file, compression, 300, 4096);
    const McapReader r(file.string());
    EXPECT_TRUE(r.summary().stopped.empty()) << r.summary().stopped;
    EXPECT_TRUE(r.summary().has_footer && r.summary().has_data_end && r.summary().has_statistics);
    EXPECT_EQ(r.summary().statistics_message_count, 300u);
    EXPECT_GT(r.summary().chunk_count, 5u);
    EXPECT_EQ(r.summary().compression_chunks.count(compression), 1u);
    if (compression == "zstd") {
      EXPECT_LT(r.summary().compressed_bytes * 3, r.summary().uncompressed_bytes);
    }
    ASSERT_EQ(r.schemas().size(), 1u);
    EXPECT_EQ(r.schemas().at(1).data, FootfallIdlText());
    ASSERT_EQ(r.channels().size(), 2u);
    EXPECT_EQ(r.channels().at(0).metadata.at("qos.durability"), "TRANSIENT_LOCAL");
    ASSERT_EQ(r.messages().size(), 300u);
    for (int i = 0; i < 300; ++i) {
      const Message& m = r.messages()[i];
      EXPECT_EQ(m.channel_id, i % 3 == 0 ? 1 : 0);
      EXPECT_EQ(m.log_time, 1000000000ull + i * 1000);
      EXPECT_EQ(m.publish_time, 999u + i);
      EXPECT_EQ(m.data, Cdr<msg::JobPubSubType>(SomeJob("r-1/" + std::to_string(i))));
    }
    // Sequences count per channel.
    EXPECT_EQ(r.messages()[3].sequence, 1u);
    EXPECT_EQ(r.messages()[2].sequence, 1u);
  }
  fs::remove_all(dir);
}

TEST(Mcap, TruncatedFileIsReadUpToItsLastCompleteRecord) {
  const fs::path dir = TempDir();
  const fs::path file = dir / "full.mcap";
  WriteLog(file, "zstd", 200, 2048);
  const std::string bytes = ReadBytes(file);
  const McapReader full(file.string());
  size_t previous = 0;
  int cuts_with_messages = 0;
  for (size_t cut = 8; cut < bytes.size() - 1; cut += 13) {
    const McapReader r(bytes.substr(0, cut), "cut.mcap");  // never throws: a cut file is a killed recorder's
    EXPECT_FALSE(r.summary().stopped.empty()) << cut;
    ASSERT_LE(r.messages().size(), full.messages().size());
    EXPECT_GE(r.messages().size(), previous) << cut;  // more bytes never give fewer messages
    previous = r.messages().size();
    for (size_t i = 0; i < r.messages().size(); ++i) ASSERT_EQ(r.messages()[i].data, full.messages()[i].data) << cut;
    cuts_with_messages += !r.messages().empty();
  }
  EXPECT_GT(cuts_with_messages, 10);
  EXPECT_EQ(previous, full.messages().size());  // cut inside the summary: every message is there
  // The message says where: the last, incomplete record's offset.
  const McapReader r(bytes.substr(0, bytes.size() / 2), "half.mcap");
  EXPECT_NE(r.summary().stopped.find("truncated at byte"), std::string::npos) << r.summary().stopped;
  fs::remove_all(dir);
}

namespace {

std::string Le(uint64_t v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  return s;
}
std::string Str(const std::string& s) { return Le(s.size(), 4) + s; }
std::string Rec(uint8_t op, const std::string& content) { return std::string(1, static_cast<char>(op)) + Le(content.size(), 8) + content; }
std::string Magic() { return std::string(reinterpret_cast<const char*>(kMagic), 8); }
std::string HeaderRecord() { return Rec(0x01, Str("") + Str("test")); }
/// A closed file around `records`: the reader treats overruns there as corruption, not truncation.
std::string Closed(const std::string& records) {
  return Magic() + HeaderRecord() + records + Rec(0x0F, Le(0, 4)) + Rec(0x02, Le(0, 8) + Le(0, 8) + Le(0, 4)) + Magic();
}
std::string ChunkRecord(uint64_t uncompressed_size, const std::string& compression, const std::string& records, uint32_t crc = 0) {
  return Rec(0x06, Le(0, 8) + Le(0, 8) + Le(uncompressed_size, 8) + Le(crc, 4) + Str(compression) + Le(records.size(), 8) + records);
}

std::string ErrorOf(const std::string& bytes, const std::string& name) {
  try {
    McapReader r(bytes, name);
  } catch (const McapError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Mcap, CorruptAndCraftedFilesGiveErrorsNamingTheFileTheOffsetAndTheField) {
  const fs::path dir = TempDir();
  try {
    McapReader r((dir / "missing.mcap").string());
    ADD_FAILURE() << "no error for a missing file";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.mcap: no such file"), std::string::npos) << e.what();
  }
  EXPECT_NE(ErrorOf("hello world, not mcap", "x.mcap").find("x.mcap (byte 0): not an MCAP file (bad magic"), std::string::npos);
  EXPECT_NE(ErrorOf(Magic() + Rec(0x04, ""), "x.mcap").find("the first record is Channel"), std::string::npos);
  // A record longer than the (closed) file.
  const std::string huge = Closed(std::string(1, '\x05') + Le(1ull << 62, 8));
  EXPECT_NE(ErrorOf(huge, "x.mcap").find("x.mcap (byte 29): Message record (opcode 0x05) of 4611686018427387904 bytes"),
            std::string::npos) << ErrorOf(huge, "x.mcap");
  // A field longer than its record.
  const std::string bad_string = Closed(Rec(0x03, Le(1, 2) + Le(1000, 4) + "abc"));
  EXPECT_NE(ErrorOf(bad_string, "x.mcap").find("Schema (byte 44): name: needs 1000 bytes, the record has 3 left"),
            std::string::npos) << ErrorOf(bad_string, "x.mcap");
  // A message before its channel.
  EXPECT_NE(ErrorOf(Closed(Rec(0x05, Le(9, 2) + Le(0, 4) + Le(0, 8) + Le(0, 8))), "x.mcap").find("channel_id: 9 has no Channel record"),
            std::string::npos);
  // A zstd bomb: 64 MiB of zeros in about 2 kB, declared as 1 kB; and a declared 1 TB.
  const std::string zeros(64 << 20, '\0');
  std::string bomb(ZSTD_compressBound(zeros.size()), '\0');
  bomb.resize(ZSTD_compress(bomb.data(), bomb.size(), zeros.data(), zeros.size(), 3));
  ASSERT_LT(bomb.size(), 10000u);
  EXPECT_NE(ErrorOf(Closed(ChunkRecord(1000, "zstd", bomb)), "x.mcap").find("uncompressed_size: 1000, but the zstd frame holds 67108864 bytes"),
            std::string::npos) << ErrorOf(Closed(ChunkRecord(1000, "zstd", bomb)), "x.mcap");
  EXPECT_NE(ErrorOf(Closed(ChunkRecord(1ull << 40, "zstd", bomb)), "x.mcap").find("uncompressed_size: 1099511627776 bytes, more than"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Closed(ChunkRecord(3, "lz4", "abc")), "x.mcap").find("compression: 'lz4' is not supported"), std::string::npos);
  // A flipped byte inside a written chunk: its CRC says so.
  const fs::path file = dir / "good.mcap";
  WriteLog(file, "", 20);
  std::string flipped = ReadBytes(file);
  const size_t at = flipped.find("r-1/7");
  ASSERT_NE(at, std::string::npos);
  flipped[at + 2] = 'X';
  EXPECT_NE(ErrorOf(flipped, "flipped.mcap").find("Chunk (byte"), std::string::npos);
  EXPECT_NE(ErrorOf(flipped, "flipped.mcap").find("uncompressed_crc: the records do not match it"), std::string::npos)
      << ErrorOf(flipped, "flipped.mcap");
  fs::remove_all(dir);
}

TEST(OmgIdl, DecodesSamplesAsTheGeneratedTypesWroteThem) {
  const IdlTypes types(FootfallIdlText());
  EXPECT_TRUE(types.HasStruct("footfall::msg::WarmStartReply"));
  EXPECT_EQ(types.StructNames().size(), 15u);
  const auto job = types.Decode("footfall::msg::Job", Cdr<msg::JobPubSubType>(SomeJob("r-1/3")));
  EXPECT_EQ(job.dump(), R"({"job_id":"r-1/3","schema_version":)" + std::to_string(msg::CURRENT_SCHEMA_VERSION) +
                            R"(,"request_id":"r-1","variant_index":3,"worker_id":"w1","attempt":1,)"
                        R"("problem_yaml":"model: bouncing_ball\n","strategy":"STRATEGY_ALM","backend":"BACKEND_NLOPT",)"
                        R"("warm_start_json":"","seed":7,"time_budget_s":2.5,"assigned_unix_ns":1234567890123456789})");
  msg::WarmStartReply reply;
  reply.request_id("r-2");
  reply.service_id("ws");
  reply.library_size(12);
  msg::WarmStartCandidate c;
  c.kind("blend");
  c.source_ids({"a", "bb", "ccc"});
  c.distances({0.5, 1.25, -3e-300});
  c.residual_before(1e-3);
  c.plan_json("{}");
  reply.candidates({c, c});
  reply.message("two");
  reply.compute_time_s(0.125);
  const auto r = types.Decode("::footfall::msg::WarmStartReply", Cdr<msg::WarmStartReplyPubSubType>(reply));
  EXPECT_EQ(r["candidates"].size(), 2u);
  EXPECT_EQ(r["candidates"][1]["source_ids"][2], "ccc");
  EXPECT_EQ(r["candidates"][1]["distances"][2].get<double>(), -3e-300);
  EXPECT_EQ(r["message"], "two");
  EXPECT_EQ(r["compute_time_s"].get<double>(), 0.125);
  msg::BestPlan best;
  best.request_id("r-3");
  best.referee().verdict(msg::REFEREE_FAIL);
  best.referee().reason("why");
  best.check().valid(true);
  best.final_plan(true);
  const auto b = types.Decode("footfall::msg::BestPlan", Cdr<msg::BestPlanPubSubType>(best));
  EXPECT_EQ(b["referee"]["verdict"], "REFEREE_FAIL");
  EXPECT_EQ(b["referee"]["reason"], "why");
  EXPECT_EQ(b["check"]["valid"], true);
  EXPECT_EQ(b["final_plan"], true);
  EXPECT_EQ(EnumeratorWord("SOLVE_MAX_ITER"), "max_iter");
}

// The schema the recorder stores per type: only what the type needs, and it decodes as the whole file.
TEST(OmgIdl, EachTypesOwnDefinitionsDecodeAsTheWholeFile) {
  const IdlTypes whole(FootfallIdlText());
  size_t largest = 0;
  for (const auto& name : whole.StructNames()) {
    const std::string text = IdlTextFor(FootfallIdlText(), name);
    EXPECT_EQ(text.find("//"), std::string::npos) << text;
    const IdlTypes alone(text);
    EXPECT_TRUE(alone.HasStruct(name)) << text;
    largest = std::max(largest, text.size());
  }
  EXPECT_LT(largest * 4, FootfallIdlText().size());
  const std::string job_idl = IdlTextFor(FootfallIdlText(), "footfall::msg::Job");
  EXPECT_EQ(job_idl.rfind("module footfall {\nmodule msg {\nconst unsigned long MAX_ID_BYTES = 64;\ntypedef string<MAX_ID_BYTES> Id;\n", 0), 0u)
      << job_idl;
  EXPECT_NE(job_idl.find("@key Id job_id;\n"), std::string::npos) << job_idl;
  EXPECT_EQ(job_idl.find("struct JobResult"), std::string::npos) << job_idl;
  EXPECT_EQ(job_idl.substr(job_idl.size() - 6), "};\n};\n");
  const std::string bytes = Cdr<msg::JobPubSubType>(SomeJob("r-1/3"));
  EXPECT_EQ(IdlTypes(job_idl).Decode("footfall::msg::Job", bytes), whole.Decode("footfall::msg::Job", bytes));
  EXPECT_THROW(IdlTextFor(FootfallIdlText(), "footfall::msg::Strategy"), IdlError);  // an enum, not a struct
}

TEST(OmgIdl, CutOrCraftedSamplesAndSchemasGiveErrorsNamingTheMember) {
  const IdlTypes types(FootfallIdlText());
  const std::string job = Cdr<msg::JobPubSubType>(SomeJob("r-1/3"));
  for (size_t n = 0; n + 4 < job.size(); ++n) EXPECT_THROW(types.Decode("footfall::msg::Job", job.substr(0, n)), IdlError) << n;
  try {
    types.Decode("footfall::msg::Job", job.substr(0, 22));
    ADD_FAILURE();
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("request_id (byte 20): needs 4 bytes, 2 left"), std::string::npos) << e.what();
  }
  msg::WorkerStatus status;
  status.worker_id("w");
  status.backends({msg::BACKEND_IPOPT});
  std::string crafted = Cdr<msg::WorkerStatusPubSubType>(status);
  // header 4, worker_id "w" 4 + 2, four uint32 from 12, current_job_id "" 4 + 1 (its NUL) at 28, then aligned to 4:
  const size_t count_at = 36;
  ASSERT_EQ(crafted.substr(count_at, 4), std::string("\x01\0\0\0", 4));
  crafted.replace(count_at, 4, std::string("\xff\xff\xff\x7f", 4));
  try {
    types.Decode("footfall::msg::WorkerStatus", crafted);
    ADD_FAILURE();
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("backends (byte 36): sequence of 2147483647 elements"), std::string::npos) << e.what();
  }
  EXPECT_THROW(types.Decode("footfall::msg::Job", "\x00\x07\x00\x00rest"), IdlError);  // XCDR2: not this decoder's
  for (const char* idl : {"union U switch (long) { case 1: long a; };", "struct S { long a[3]; };", "struct S {};",
                          "struct S { Unknown a; };", "module m { struct S { long a; };", "struct S { string<N> s; };"}) {
    try {
      IdlTypes t(idl);
      ADD_FAILURE() << idl;
    } catch (const IdlError& e) {
      EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos) << idl << ": " << e.what();
    }
  }
}

namespace {

std::string ExampleText(const std::string& name) {
  std::ifstream in(std::string(FOOTFALL_EXAMPLES) + "/" + name);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// A log of one request: two jobs (relax, alm) and their results as given.
void WriteRequestLog(const fs::path& path, const std::vector<msg::JobResult>& results) {
  McapWriter w(path.string());
  const uint16_t js = w.AddSchema("footfall::msg::Job", "omgidl", FootfallIdlText());
  const uint16_t rs = w.AddSchema("footfall::msg::JobResult", "omgidl", FootfallIdlText());
  const uint16_t jobs = w.AddChannel(js, "footfall/job", "cdr", {});
  const uint16_t res = w.AddChannel(rs, "footfall/job_result", "cdr", {});
  uint64_t t = 1;
  for (int v = 0; v < 2; ++v) {
    msg::Job j = SomeJob("r-1/" + std::to_string(v));
    j.attempt(0);
    j.seed(0);
    j.problem_yaml(ExampleText("ball_throw.yaml"));
    j.strategy(v == 0 ? msg::STRATEGY_RELAX : msg::STRATEGY_ALM);
    j.backend(msg::BACKEND_IPOPT);
    w.Write(jobs, t, t, Cdr<msg::JobPubSubType>(j));
    ++t;
  }
  for (const auto& r : results) w.Write(res, t, t, Cdr<msg::JobResultPubSubType>(r)), ++t;
  w.Close();
}

}  // namespace

// The re-solve compares what it reruns with what was recorded, and can say no: a recorded cost that
// is not what the solve gives is a mismatch; a cancelled job is not comparable. Rerunning the same
// log twice gives the same numbers to the last bit (the determinism docs/logs.md states).
TEST(Resolve, ReportsMatchesMismatchesAndJobsThatCannotBeCompared) {
  const fs::path dir = TempDir();
  const fs::path first = dir / "first.mcap";
  WriteRequestLog(first, {});
  const ResolveReport once = Resolve(McapReader(first.string()), "r-1");
  ASSERT_EQ(once.jobs.size(), 2u);
  const ResolveReport twice = Resolve(McapReader(first.string()), "r-1");
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(once.jobs[i].resolved.status, "solved") << once.jobs[i].resolved.message;
    EXPECT_EQ(once.jobs[i].resolved.cost, twice.jobs[i].resolved.cost);
    EXPECT_EQ(once.jobs[i].resolved.iterations, twice.jobs[i].resolved.iterations);
    ASSERT_EQ(once.jobs[i].resolved.trajectory.size(), twice.jobs[i].resolved.trajectory.size());
    for (size_t k = 0; k < once.jobs[i].resolved.trajectory.size(); ++k)
      EXPECT_EQ(once.jobs[i].resolved.trajectory[k].q, twice.jobs[i].resolved.trajectory[k].q);
    EXPECT_FALSE(once.jobs[i].comparable);  // nothing recorded
  }
  // Recorded results: relax as solved (its plan, but a cost off by 1e-9), alm cancelled.
  msg::JobResult relax;
  relax.job_id("r-1/0");
  relax.request_id("r-1");
  relax.status(msg::SOLVE_SOLVED);
  relax.cost(once.jobs[0].resolved.cost + 1e-9);
  relax.iterations(once.jobs[0].resolved.iterations);
  relax.plan_json(cito::PlanToJson(once.jobs[0].resolved));
  msg::JobResult alm;
  alm.job_id("r-1/1");
  alm.request_id("r-1");
  alm.status(msg::SOLVE_CANCELLED);
  alm.message("cancelled");
  const fs::path second = dir / "second.mcap";
  WriteRequestLog(second, {relax, alm});
  const ResolveReport report = Resolve(McapReader(second.string()), "r-1");
  ASSERT_EQ(report.jobs.size(), 2u);
  EXPECT_TRUE(report.jobs[0].comparable);
  EXPECT_FALSE(report.jobs[0].matches);
  EXPECT_EQ(report.jobs[0].max_q_difference, 0.0);
  EXPECT_FALSE(report.jobs[1].comparable);
  EXPECT_FALSE(report.AllMatch());
  EXPECT_NE(FormatResolveReport(report).find("MISMATCH"), std::string::npos) << FormatResolveReport(report);
  EXPECT_NE(FormatResolveReport(report).find("not comparable: the recorded job was cancelled"), std::string::npos);
  // With the exact cost it matches.
  relax.cost(once.jobs[0].resolved.cost);
  WriteRequestLog(second, {relax, alm});
  const ResolveReport exact = Resolve(McapReader(second.string()), "r-1");
  EXPECT_TRUE(exact.jobs[0].matches) << FormatResolveReport(exact);
  EXPECT_TRUE(exact.AllMatch());
  EXPECT_THROW(Resolve(McapReader(second.string()), "r-404"), std::runtime_error);
  fs::remove_all(dir);
}
