#pragma once
/// @file mcap.h
/// @brief A compact writer and reader of MCAP files (the published MCAP format specification,
///        version 0, https://mcap.dev/spec; section names below are the specification's).
///
/// File layout (spec "File Structure"):
///   <Magic><Header><Data section>[<Summary section>][<Summary Offset section>]<Footer><Magic>
/// Every record is <opcode uint8><content length uint64><content>; integers little-endian; a
/// String is uint32 length + UTF-8 bytes, Bytes are uint32 length + bytes, a Map or Array is a
/// uint32 byte length + its entries (spec "Serialization").
///
/// What the writer writes: Header (profile ""), each Schema and Channel record in the data section as
/// soon as it is added (outside chunks, so a file cut short keeps every channel), Message records in Chunks of
/// about `chunk_size` bytes (compression "" or "zstd", uncompressed CRC-32 always), each chunk
/// followed by its Message Index records; at Close: Data End (with the data section's CRC-32), the
/// summary section (Schema, Channel, Statistics, Chunk Index records), one Summary Offset per group,
/// Footer (summary CRC-32) and the closing magic.
///
/// What the reader reads: any MCAP file's data section record by record, chunks decompressed, with
/// Schema, Channel and Message records collected (others skipped, spec "unknown records must be
/// ignored"); a file without its summary or footer (a recorder killed with kill -9) is read up to
/// its last complete record, and says where it stopped. Every length is checked against the bytes
/// that remain before anything is allocated or read, and a chunk's declared uncompressed size
/// against a bound: bad input gives McapError naming the file, the byte offset and the field.

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace footfall::logs {

/// Record opcodes (spec "Records").
enum class Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// The 8 magic bytes that open and close every MCAP file (spec "Magic"): 0x89 "MCAP" '0' "\r\n".
inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// CRC-32 (ISO-HDLC, as zlib's crc32: polynomial 0xEDB88320 reflected, init and final xor ~0) that the
/// specification uses for chunks, the data section and the summary. `crc` continues a running one.
uint32_t Crc32(const void* data, size_t size, uint32_t crc = 0);

/// @brief Bad MCAP input: the message names the file, the byte offset and the field.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Schema record (spec "Schema (op=0x03)"): id 0 is reserved ("no schema").
struct Schema {
  uint16_t id = 0;
  std::string name;      ///< e.g. "footfall::msg::Job"
  std::string encoding;  ///< e.g. "omgidl", "jsonschema"
  std::string data;      ///< e.g. the IDL text
};

/// Channel record (spec "Channel (op=0x04)").
struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< e.g. "cdr", "json"
  std::map<std::string, std::string> metadata;
};

/// Message record (spec "Message (op=0x05)"): times in nanoseconds (since the Unix epoch here).
struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::string data;
};

/// @brief How McapWriter writes.
struct McapWriterOptions {
  std::string compression;          ///< "" (none) or "zstd"
  int zstd_level = 3;               ///< zstd's default level
  uint64_t chunk_size = 1 << 20;    ///< a chunk is closed once its uncompressed records reach this
  std::string library = "footfall"; ///< Header.library
};

/// @brief Writes one MCAP file. Not thread-safe: one thread writes (the recorder's writer thread).
///
/// A chunk is written to the file when it is full (and flushed), so a process killed with kill -9
/// loses at most the chunk it was filling; Close() writes the rest, the summary and the footer.
class McapWriter {
 public:
  /// Opens `path` for writing (truncates) and writes the magic and Header.
  /// @throws McapError naming the file if it cannot be created.
  McapWriter(const std::string& path, McapWriterOptions options = {});
  ~McapWriter();  ///< Close()s, logging nothing: call Close() to see errors
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Adds a schema; returns its id (1, 2, ...). The record is written before the next message.
  uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Adds a channel; returns its id (0, 1, ...).
  uint16_t AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const std::map<std::string, std::string>& metadata);
  /// Appends a message (its sequence is the channel's count so far). Times in ns.
  /// @throws McapError naming the file on a write error or an unknown channel.
  void Write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, std::string_view data);
  /// Writes the open chunk (if any) to the file now, e.g. when it has been open for a while: what is
  /// written survives a kill -9.
  void CloseChunk();
  /// Finishes the file: last chunk, Data End, summary, Footer, magic. Idempotent.
  /// @throws McapError naming the file on a write error.
  void Close();

  /// Bytes written to the file so far (closed chunks; the open chunk is not counted).
  uint64_t file_bytes() const { return offset_; }
  /// Bytes of the open chunk's records, and messages written in all.
  uint64_t open_chunk_bytes() const { return chunk_.size(); }
  uint64_t message_count() const { return message_count_; }
  const std::string& path() const { return path_; }

 private:
  struct ChunkIndexEntry {
    uint64_t start_time, end_time, offset, length, message_index_length, compressed_size, uncompressed_size;
    std::map<uint16_t, uint64_t> message_index_offsets;
  };
  void WriteToFile(const std::string& bytes);

  std::string path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;  ///< running CRC of everything written before Data End
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::string chunk_;  ///< uncompressed records of the open chunk
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  ///< channel -> (log_time, offset)
  std::vector<ChunkIndexEntry> chunk_indexes_;
  uint64_t message_count_ = 0, first_time_ = UINT64_MAX, last_time_ = 0;
  bool closed_ = false;
  bool data_ended_ = false;  ///< Data End written: later bytes are not in data_crc_
};

/// @brief What McapReader found, besides the messages.
struct McapSummary {
  uint64_t file_size = 0;
  uint64_t chunk_count = 0;
  std::map<std::string, uint64_t> compression_chunks;  ///< compression ("" = none) -> chunks
  uint64_t compressed_bytes = 0, uncompressed_bytes = 0;  ///< of all chunks
  bool has_data_end = false;   ///< Data End record seen (the file was closed)
  bool has_footer = false;     ///< Footer and closing magic present
  bool has_statistics = false; ///< a Statistics record in the summary
  uint64_t statistics_message_count = 0;
  /// Where reading stopped early, e.g. "truncated at byte 10500: record (opcode 0x06) of 70000
  /// bytes, 2000 left"; empty when the whole file was read.
  std::string stopped;
  std::string header_profile, header_library;
};

/// @brief Bounds for reading untrusted files.
struct McapReadLimits {
  uint64_t max_chunk_uncompressed = 512ull << 20;  ///< a chunk may not declare more (zstd bombs)
  uint64_t max_file_size = 8ull << 30;             ///< the reader holds the file in memory
};

/// @brief Reads a whole MCAP file into memory and collects its schemas, channels and messages.
class McapReader {
 public:
  /// Reads `path`. A file cut short is read up to its last complete record (summary().stopped says
  /// where); anything else that is malformed throws.
  /// @throws McapError naming the file, the offset and the field: missing or unreadable file, bad
  ///         magic, a Header that is not first, a record longer than the file, a malformed field,
  ///         a chunk whose CRC, size or compression does not check, a message on an unknown channel.
  explicit McapReader(const std::string& path, const McapReadLimits& limits = {});
  /// Reads from memory (`name` is used in messages), as above.
  McapReader(std::string bytes, const std::string& name, const McapReadLimits& limits = {});

  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  /// Every message in file order (for Footfall's recorder: log-time order).
  const std::vector<Message>& messages() const { return messages_; }
  const McapSummary& summary() const { return summary_; }
  const std::string& name() const { return name_; }
  /// The schema of a channel, or nullptr (schema id 0 or unknown).
  const Schema* SchemaOf(const Channel& channel) const;

 private:
  void Parse(const McapReadLimits& limits);
  void ParseRecords(std::string_view records, uint64_t base, bool in_chunk, const McapReadLimits& limits);

  std::string name_;
  std::string bytes_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<Message> messages_;
  McapSummary summary_;
};

}  // namespace footfall::logs
