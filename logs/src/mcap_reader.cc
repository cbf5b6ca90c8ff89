// McapReader: record layouts from the MCAP specification (https://mcap.dev/spec), section named at
// each record. Untrusted input: every length is checked before it is used.
#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "footfall/logs/mcap.h"
#include "mcap_bytes.h"

namespace footfall::logs {

using detail::Decoder;

namespace {

const char* OpcodeName(uint8_t op) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::kHeader: return "Header";
    case Opcode::kFooter: return "Footer";
    case Opcode::kSchema: return "Schema";
    case Opcode::kChannel: return "Channel";
    case Opcode::kMessage: return "Message";
    case Opcode::kChunk: return "Chunk";
    case Opcode::kMessageIndex: return "MessageIndex";
    case Opcode::kChunkIndex: return "ChunkIndex";
    case Opcode::kAttachment: return "Attachment";
    case Opcode::kAttachmentIndex: return "AttachmentIndex";
    case Opcode::kStatistics: return "Statistics";
    case Opcode::kMetadata: return "Metadata";
    case Opcode::kMetadataIndex: return "MetadataIndex";
    case Opcode::kSummaryOffset: return "SummaryOffset";
    case Opcode::kDataEnd: return "DataEnd";
  }
  return "unknown record";
}

std::string Hex(uint8_t op) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02x", op);
  return b;
}

bool EndsWithMagic(const std::string& bytes) {
  return bytes.size() >= 16 && std::memcmp(bytes.data() + bytes.size() - 8, kMagic, 8) == 0;
}

std::string ReadFile(const std::string& path, const McapReadLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw McapError(path + ": no such file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw McapError(path + ": cannot read: " + ec.message());
  if (size > limits.max_file_size)
    throw McapError(path + ": " + std::to_string(size) + " bytes, more than this reader holds (" +
                    std::to_string(limits.max_file_size) + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(path + ": cannot open: " + std::strerror(errno));
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<uint64_t>(in.gcount()) != size) throw McapError(path + ": read failed");
  return bytes;
}

}  // namespace

McapReader::McapReader(const std::string& path, const McapReadLimits& limits)
    : name_(path), bytes_(ReadFile(path, limits)) {
  Parse(limits);
}

McapReader::McapReader(std::string bytes, const std::string& name, const McapReadLimits& limits)
    : name_(name), bytes_(std::move(bytes)) {
  if (bytes_.size() > limits.max_file_size) throw McapError(name_ + ": too large");
  Parse(limits);
}

const Schema* McapReader::SchemaOf(const Channel& channel) const {
  auto it = schemas_.find(channel.schema_id);
  return it == schemas_.end() ? nullptr : &it->second;
}

void McapReader::Parse(const McapReadLimits& limits) {
  summary_.file_size = bytes_.size();
  if (bytes_.size() < 8 || std::memcmp(bytes_.data(), kMagic, 8) != 0)
    throw McapError(name_ + " (byte 0): not an MCAP file (bad magic; expected \\x89MCAP0\\r\\n)");
  ParseRecords(std::string_view(bytes_).substr(8), 8, false, limits);
}

void McapReader::ParseRecords(std::string_view in, uint64_t base, bool in_chunk, const McapReadLimits& limits) {
  // A closed file ends with the magic: then a record that overruns the file is corruption. A file
  // without it was cut short (a killed recorder): its last, incomplete record is where reading stops.
  const bool closed_file = !in_chunk && EndsWithMagic(bytes_);
  const std::string context = in_chunk ? name_ + ": chunk at byte " + std::to_string(base) : name_;
  size_t pos = 0;
  bool seen_header = in_chunk;
  while (pos < in.size()) {
    const uint64_t at = base + pos;
    const size_t left = in.size() - pos;
    if (!in_chunk && summary_.has_footer) {
      if (left == 8 && std::memcmp(in.data() + pos, kMagic, 8) == 0) return;
      throw McapError(name_ + " (byte " + std::to_string(at) + "): bytes after the Footer are not the closing magic");
    }
    if (left < 9) {
      if (in_chunk || closed_file)
        throw McapError(context + " (byte " + std::to_string(at) + "): " + std::to_string(left) +
                        " bytes left, less than a record's opcode and length");
      summary_.stopped = "truncated at byte " + std::to_string(at) + ": " + std::to_string(left) +
                         " bytes left, less than a record's opcode and length";
      return;
    }
    const auto op = static_cast<uint8_t>(in[pos]);
    uint64_t length = 0;
    for (int i = 0; i < 8; ++i) length |= static_cast<uint64_t>(static_cast<uint8_t>(in[pos + 1 + i])) << (8 * i);
    if (length > left - 9) {
      const std::string what = std::string(OpcodeName(op)) + " record (opcode " + Hex(op) + ") of " +
                               std::to_string(length) + " bytes, " + std::to_string(left - 9) + " left";
      if (in_chunk || closed_file)
        throw McapError(context + " (byte " + std::to_string(at) + "): " + what + (in_chunk ? " in the chunk" : " in the file"));
      summary_.stopped = "truncated at byte " + std::to_string(at) + ": " + what;
      return;
    }
    const std::string_view content = in.substr(pos + 9, length);
    Decoder d(content, context + ": " + OpcodeName(op), at + 9);
    if (!seen_header && op != static_cast<uint8_t>(Opcode::kHeader))
      throw McapError(name_ + " (byte " + std::to_string(at) + "): the first record is " + OpcodeName(op) +
                      " (opcode " + Hex(op) + "), not the Header");
    switch (static_cast<Opcode>(op)) {
      case Opcode::kHeader:  // spec "Header (op=0x01)"
        if (seen_header) d.Fail("a second Header");
        seen_header = true;
        summary_.header_profile = d.String("profile");
        summary_.header_library = d.String("library");
        break;
      case Opcode::kSchema: {  // spec "Schema (op=0x03)"
        Schema s;
        s.id = d.U16("id");
        s.name = d.String("name");
        s.encoding = d.String("encoding");
        s.data = d.String("data");
        if (s.id == 0) d.Fail("id: 0 is reserved (no schema)");
        auto [it, fresh] = schemas_.emplace(s.id, s);
        if (!fresh && (it->second.name != s.name || it->second.data != s.data))
          d.Fail("id " + std::to_string(s.id) + ": redefined with other content");
        break;
      }
      case Opcode::kChannel: {  // spec "Channel (op=0x04)"
        Channel c;
        c.id = d.U16("id");
        c.schema_id = d.U16("schema_id");
        c.topic = d.String("topic");
        c.message_encoding = d.String("message_encoding");
        c.metadata = d.StringMap("metadata");
        if (c.schema_id != 0 && !schemas_.count(c.schema_id))
          d.Fail("schema_id: " + std::to_string(c.schema_id) + " has no Schema record before it");
        auto [it, fresh] = channels_.emplace(c.id, c);
        if (!fresh && it->second.topic != c.topic) d.Fail("id " + std::to_string(c.id) + ": redefined with another topic");
        break;
      }
      case Opcode::kMessage: {  // spec "Message (op=0x05)"
        Message m;
        m.channel_id = d.U16("channel_id");
        m.sequence = d.U32("sequence");
        m.log_time = d.U64("log_time");
        m.publish_time = d.U64("publish_time");
        m.data = std::string(d.Rest());
        if (!channels_.count(m.channel_id))
          d.Fail("channel_id: " + std::to_string(m.channel_id) + " has no Channel record before it");
        messages_.push_back(std::move(m));
        break;
      }
      case Opcode::kChunk: {  // spec "Chunk (op=0x06)"
        if (in_chunk) d.Fail("a chunk inside a chunk");
        d.U64("message_start_time");
        d.U64("message_end_time");
        const uint64_t size_at = d.offset();
        const uint64_t uncompressed_size = d.U64("uncompressed_size");
        const uint64_t crc_at = d.offset();
        const uint32_t crc = d.U32("uncompressed_crc");
        const uint64_t compression_at = d.offset();
        const std::string compression = d.String("compression");
        const uint64_t records_at = d.offset();
        const std::string_view records = d.Bytes64("records");
        if (uncompressed_size > limits.max_chunk_uncompressed)
          d.FailAt(size_at, "uncompressed_size: " + std::to_string(uncompressed_size) + " bytes, more than the " +
                 std::to_string(limits.max_chunk_uncompressed) + " this reader accepts");
        std::string plain;
        if (compression.empty()) {
          if (records.size() != uncompressed_size)
            d.FailAt(size_at, "uncompressed_size: " + std::to_string(uncompressed_size) + ", but the records are " +
                   std::to_string(records.size()) + " bytes");
          plain = std::string(records);
        } else if (compression == "zstd") {
          const unsigned long long declared = ZSTD_getFrameContentSize(records.data(), records.size());
          if (declared == ZSTD_CONTENTSIZE_ERROR) d.FailAt(records_at, "records: not a zstd frame");
          if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != uncompressed_size)
            d.FailAt(size_at, "uncompressed_size: " + std::to_string(uncompressed_size) + ", but the zstd frame holds " +
                   std::to_string(declared) + " bytes");
          plain.resize(uncompressed_size);  // bounded above: the output can never grow past it
          const size_t n = ZSTD_decompress(plain.data(), plain.size(), records.data(), records.size());
          if (ZSTD_isError(n)) d.FailAt(records_at, std::string("records: zstd: ") + ZSTD_getErrorName(n));
          if (n != uncompressed_size)
            d.FailAt(size_at, "uncompressed_size: " + std::to_string(uncompressed_size) + ", but zstd gave " + std::to_string(n));
        } else {
          d.FailAt(compression_at, "compression: '" + compression + "' is not supported (\"\" or \"zstd\")");
        }
        if (crc != 0 && Crc32(plain.data(), plain.size()) != crc) d.FailAt(crc_at, "uncompressed_crc: the records do not match it");
        ++summary_.chunk_count;
        ++summary_.compression_chunks[compression];
        summary_.compressed_bytes += records.size();
        summary_.uncompressed_bytes += plain.size();
        ParseRecords(plain, at, true, limits);
        break;
      }
      case Opcode::kDataEnd:  // spec "Data End (op=0x0F)"
        if (in_chunk) d.Fail("Data End inside a chunk");
        d.U32("data_section_crc");
        summary_.has_data_end = true;
        break;
      case Opcode::kStatistics:  // spec "Statistics (op=0x0B)"
        summary_.statistics_message_count = d.U64("message_count");
        summary_.has_statistics = true;
        break;
      case Opcode::kFooter:  // spec "Footer (op=0x02)"
        if (in_chunk) d.Fail("Footer inside a chunk");
        d.U64("summary_start");
        d.U64("summary_offset_start");
        d.U32("summary_crc");
        summary_.has_footer = true;
        break;
      default:  // spec: readers ignore records they do not use (indexes, attachments, metadata, future ones)
        if (in_chunk && op != static_cast<uint8_t>(Opcode::kSchema) && op != static_cast<uint8_t>(Opcode::kChannel) &&
            op != static_cast<uint8_t>(Opcode::kMessage) && op < 0x80 && op != 0x00 && op <= 0x0F)
          d.Fail(std::string(OpcodeName(op)) + " records do not belong in a chunk");
        break;
    }
    pos += 9 + length;
  }
  if (!in_chunk && !summary_.has_footer && summary_.stopped.empty())
    summary_.stopped = "no Footer: the file ends at byte " + std::to_string(base + in.size()) + " after a complete record";
}

}  // namespace footfall::logs
