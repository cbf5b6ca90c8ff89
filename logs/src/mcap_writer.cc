// McapWriter: record layouts from the MCAP specification (https://mcap.dev/spec), section named at
// each record.
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "footfall/logs/mcap.h"
#include "mcap_bytes.h"

namespace footfall::logs {

using detail::Encoder;
using detail::Record;

uint32_t Crc32(const void* data, size_t size, uint32_t crc) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const uint8_t*>(data);
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

namespace {

std::string SchemaRecord(const Schema& s) {  // spec "Schema (op=0x03)"
  Encoder e;
  e.U16(s.id);
  e.String(s.name);
  e.String(s.encoding);
  e.String(s.data);  // uint32-length-prefixed Bytes
  return Record(Opcode::kSchema, e.out());
}

std::string ChannelRecord(const Channel& c) {  // spec "Channel (op=0x04)"
  Encoder e;
  e.U16(c.id);
  e.U16(c.schema_id);
  e.String(c.topic);
  e.String(c.message_encoding);
  e.StringMap(c.metadata);
  return Record(Opcode::kChannel, e.out());
}

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterOptions options) : path_(path), options_(std::move(options)) {
  if (!options_.compression.empty() && options_.compression != "zstd")
    throw McapError(path_ + ": compression '" + options_.compression + "' is not supported (\"\" or \"zstd\")");
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) throw McapError(path_ + ": cannot create: " + std::strerror(errno));
  WriteToFile(std::string(reinterpret_cast<const char*>(kMagic), sizeof kMagic));
  Encoder header;  // spec "Header (op=0x01)": profile, library
  header.String("");
  header.String(options_.library);
  WriteToFile(Record(Opcode::kHeader, header.out()));
  std::fflush(file_);
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (const std::exception&) {
  }
}

void McapWriter::WriteToFile(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw McapError(path_ + ": write failed at byte " + std::to_string(offset_) + ": " + std::strerror(errno));
  if (!data_ended_) data_crc_ = Crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
}

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  WriteToFile(SchemaRecord(s));
  std::fflush(file_);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t McapWriter::AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                const std::map<std::string, std::string>& metadata) {
  Channel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  WriteToFile(ChannelRecord(c));
  std::fflush(file_);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::Write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, std::string_view data) {
  if (closed_) throw McapError(path_ + ": write after close");
  if (channel_id >= channels_.size()) throw McapError(path_ + ": message on unknown channel " + std::to_string(channel_id));
  if (chunk_.empty()) chunk_start_ = log_time, chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Encoder e;  // spec "Message (op=0x05)": channel_id, sequence, log_time, publish_time, data (the rest)
  e.U16(channel_id);
  e.U32(static_cast<uint32_t>(channel_counts_[channel_id]++));
  e.U64(log_time);
  e.U64(publish_time);
  e.Raw(data);
  chunk_ += Record(Opcode::kMessage, e.out());
  ++message_count_;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  if (chunk_.size() >= options_.chunk_size) CloseChunk();
}

void McapWriter::CloseChunk() {
  if (chunk_.empty()) return;
  std::string compressed;
  if (options_.compression == "zstd") {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) throw McapError(path_ + ": zstd: " + ZSTD_getErrorName(n));
    compressed.resize(n);
  }
  const std::string& records = options_.compression.empty() ? chunk_ : compressed;
  Encoder e;  // spec "Chunk (op=0x06)"
  e.U64(chunk_start_);
  e.U64(chunk_end_);
  e.U64(chunk_.size());                       // uncompressed_size
  e.U32(Crc32(chunk_.data(), chunk_.size())); // uncompressed_crc
  e.String(options_.compression);
  e.U64(records.size());  // records: uint64 length, then the (compressed) bytes
  e.Raw(records);
  ChunkIndexEntry index{chunk_start_, chunk_end_, offset_, 0, 0, records.size(), chunk_.size(), {}};
  std::string out = Record(Opcode::kChunk, e.out());
  index.length = out.size();
  // spec "Message Index (op=0x07)": channel_id, records Array<(log_time, offset in the uncompressed chunk)>.
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    Encoder array;
    for (const auto& [time, at] : entries) {
      array.U64(time);
      array.U64(at);
    }
    Encoder mi;
    mi.U16(channel);
    mi.String(array.out());  // uint32 byte length + entries
    index.message_index_offsets[channel] = offset_ + out.size();
    const std::string record = Record(Opcode::kMessageIndex, mi.out());
    index.message_index_length += record.size();
    out += record;
  }
  WriteToFile(out);
  std::fflush(file_);
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::Close() {
  if (closed_ || file_ == nullptr) return;
  closed_ = true;
  CloseChunk();
  {
    Encoder e;  // spec "Data End (op=0x0F)": CRC of everything before this record, magic included
    e.U32(data_crc_);
    data_ended_ = true;
    WriteToFile(Record(Opcode::kDataEnd, e.out()));
  }
  // Summary section (spec "Summary Section"): groups of one opcode each, a Summary Offset per group.
  const uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    Opcode op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    Group g{op, summary_start + summary.size(), 0};
    for (const auto& r : records) summary += r;
    g.length = summary_start + summary.size() - g.start;
    groups.push_back(g);
  };
  std::vector<std::string> records;
  for (const auto& s : schemas_) records.push_back(SchemaRecord(s));
  group(Opcode::kSchema, records);
  records.clear();
  for (const auto& c : channels_) records.push_back(ChannelRecord(c));
  group(Opcode::kChannel, records);
  {
    Encoder e;  // spec "Statistics (op=0x0B)"
    e.U64(message_count_);
    e.U16(static_cast<uint16_t>(schemas_.size()));
    e.U32(static_cast<uint32_t>(channels_.size()));
    e.U32(0);  // attachment_count
    e.U32(0);  // metadata_count
    e.U32(static_cast<uint32_t>(chunk_indexes_.size()));
    e.U64(message_count_ ? first_time_ : 0);
    e.U64(message_count_ ? last_time_ : 0);
    Encoder counts;  // Map<uint16 channel_id, uint64 count>
    for (const auto& [channel, n] : channel_counts_) {
      counts.U16(channel);
      counts.U64(n);
    }
    e.String(counts.out());
    group(Opcode::kStatistics, {Record(Opcode::kStatistics, e.out())});
  }
  records.clear();
  for (const auto& c : chunk_indexes_) {
    Encoder e;  // spec "Chunk Index (op=0x08)"
    e.U64(c.start_time);
    e.U64(c.end_time);
    e.U64(c.offset);
    e.U64(c.length);
    Encoder offsets;  // Map<uint16 channel_id, uint64 offset>
    for (const auto& [channel, at] : c.message_index_offsets) {
      offsets.U16(channel);
      offsets.U64(at);
    }
    e.String(offsets.out());
    e.U64(c.message_index_length);
    e.String(options_.compression);
    e.U64(c.compressed_size);
    e.U64(c.uncompressed_size);
    records.push_back(Record(Opcode::kChunkIndex, e.out()));
  }
  group(Opcode::kChunkIndex, records);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) {
    Encoder e;  // spec "Summary Offset (op=0x0E)": group_opcode, group_start, group_length
    e.U8(static_cast<uint8_t>(g.op));
    e.U64(g.start);
    e.U64(g.length);
    summary += Record(Opcode::kSummaryOffset, e.out());
  }
  // spec "Footer (op=0x02)": summary_start, summary_offset_start, summary_crc (CRC of the summary
  // section, the summary offset section and the footer up to and including summary_offset_start).
  Encoder footer;
  footer.U8(static_cast<uint8_t>(Opcode::kFooter));
  footer.U64(8 + 8 + 4);
  footer.U64(summary_start);
  footer.U64(summary_offset_start);
  std::string tail = summary + footer.out();
  const uint32_t crc = Crc32(tail.data(), tail.size());
  Encoder crc_bytes;
  crc_bytes.U32(crc);
  tail += crc_bytes.out();
  tail.append(reinterpret_cast<const char*>(kMagic), sizeof kMagic);
  WriteToFile(tail);
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) throw McapError(path_ + ": could not finish the file: " + std::strerror(errno));
}

}  // namespace footfall::logs
