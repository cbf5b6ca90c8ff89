#pragma once
// Little-endian field encoding and decoding of MCAP records (spec "Serialization"), shared by the
// writer and the reader. The decoder checks every length against what remains and names the field.
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>

#include "footfall/logs/mcap.h"

namespace footfall::logs::detail {

/// Appends fields to a record's content.
class Encoder {
 public:
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U16(uint16_t v) { Le(v, 2); }
  void U32(uint32_t v) { Le(v, 4); }
  void U64(uint64_t v) { Le(v, 8); }
  void Raw(std::string_view s) { out_.append(s); }
  void String(std::string_view s) {
    U32(static_cast<uint32_t>(s.size()));
    Raw(s);
  }
  void StringMap(const std::map<std::string, std::string>& m) {
    Encoder entries;
    for (const auto& [k, v] : m) {
      entries.String(k);
      entries.String(v);
    }
    String(entries.out_);  // uint32 byte length, then the entries
  }
  std::string& out() { return out_; }

 private:
  void Le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  std::string out_;
};

/// One whole record: opcode, uint64 content length, content.
inline std::string Record(Opcode op, const std::string& content) {
  Encoder e;
  e.U8(static_cast<uint8_t>(op));
  e.U64(content.size());
  e.Raw(content);
  return std::move(e.out());
}

/// Reads fields of one record's content; `where` is prefixed to every error ("run.mcap: byte 120:
/// Channel").
class Decoder {
 public:
  Decoder(std::string_view content, std::string where, uint64_t offset)
      : in_(content), where_(std::move(where)), offset_(offset) {}
  uint8_t U8(const char* field) { return static_cast<uint8_t>(Take(1, field)[0]); }
  uint16_t U16(const char* field) { return static_cast<uint16_t>(Le(Take(2, field))); }
  uint32_t U32(const char* field) { return static_cast<uint32_t>(Le(Take(4, field))); }
  uint64_t U64(const char* field) { return Le(Take(8, field)); }
  std::string_view Bytes32(const char* field) {
    const uint32_t n = U32(field);
    return Take(n, field);
  }
  std::string String(const char* field) { return std::string(Bytes32(field)); }
  std::string_view Bytes64(const char* field) {
    const uint64_t n = U64(field);
    return Take(n, field);
  }
  std::map<std::string, std::string> StringMap(const char* field) {
    Decoder entries(Bytes32(field), where_, offset_ + pos_);
    std::map<std::string, std::string> m;
    while (!entries.done()) {
      std::string k = entries.String(field);
      m[k] = entries.String(field);
    }
    return m;
  }
  std::string_view Rest() {
    std::string_view r = in_.substr(pos_);
    pos_ = in_.size();
    return r;
  }
  bool done() const { return pos_ >= in_.size(); }
  uint64_t offset() const { return offset_ + pos_; }
  [[noreturn]] void Fail(const std::string& what) const { FailAt(offset_ + pos_, what); }
  /// As Fail, naming the field that starts at file offset `at` (one read earlier).
  [[noreturn]] void FailAt(uint64_t at, const std::string& what) const {
    throw McapError(where_ + " (byte " + std::to_string(at) + "): " + what);
  }

 private:
  std::string_view Take(uint64_t n, const char* field) {
    if (n > in_.size() - pos_)
      Fail(std::string(field) + ": needs " + std::to_string(n) + " bytes, the record has " +
           std::to_string(in_.size() - pos_) + " left");
    std::string_view s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  static uint64_t Le(std::string_view b) {
    uint64_t v = 0;
    for (size_t i = 0; i < b.size(); ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(b[i])) << (8 * i);
    return v;
  }
  std::string_view in_;
  size_t pos_ = 0;
  std::string where_;
  uint64_t offset_;
};

}  // namespace footfall::logs::detail
