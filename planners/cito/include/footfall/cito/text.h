#pragma once
/// @file text.h
/// @brief Cutting text for messages and bounded fields without splitting a UTF-8 character.

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace footfall::cito {

/// The longest prefix of `text` of at most `max_bytes` bytes that does not end inside a UTF-8
/// character (continuation bytes 10xxxxxx are backed off).
inline std::string Utf8Prefix(const std::string& text, size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  size_t cut = max_bytes;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut);
}

/// Longest text a message quotes: a value from a file or a sample is echoed up to this many bytes.
inline constexpr size_t kMaxQuotedBytes = 80;

/// `text` as a message quotes it: whole if short, else its first bytes and how long it was,
/// e.g. "aaaa... (10485760 bytes)". A 10 MB value never ends up whole in a message.
inline std::string Excerpt(const std::string& text, size_t max_bytes = kMaxQuotedBytes) {
  if (text.size() <= max_bytes) return text;
  return Utf8Prefix(text, max_bytes) + "... (" + std::to_string(text.size()) + " bytes)";
}

/// FNV-1a 64 of `text` (not cryptographic: checksums and short ids).
inline uint64_t Fnv1a64(const std::string& text) {
  uint64_t h = 14695981039346656037ULL;  // offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;  // FNV prime
  }
  return h;
}

/// Fnv1a64 of `text` as 16 lower-case hex digits.
inline std::string Fnv1a64Hex(const std::string& text) {
  const uint64_t h = Fnv1a64(text);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

/// An id made of `base` and `suffix` within `max_bytes`: `base + suffix` if it fits; else the
/// longest UTF-8-whole prefix of `base` that leaves room, "~", Fnv1a64Hex(base), then `suffix`.
/// The same inputs give the same id; different bases give different ids unless their 64-bit hashes
/// collide. E.g. with max_bytes 64, a 64-byte request id and suffix "/0" give
/// "<its first 45 bytes>~<16 hex digits>/0" (docs/topics.md "Ids").
/// @throws std::invalid_argument if `suffix` leaves no room for the hash.
inline std::string DerivedText(const std::string& base, const std::string& suffix, size_t max_bytes) {
  if (base.size() + suffix.size() <= max_bytes) return base + suffix;
  constexpr size_t kHashPart = 1 + 16;  // "~" and 16 hex digits
  if (suffix.size() + kHashPart >= max_bytes) throw std::invalid_argument("DerivedText: suffix too long");
  return Utf8Prefix(base, max_bytes - kHashPart - suffix.size()) + "~" + Fnv1a64Hex(base) + suffix;
}

}  // namespace footfall::cito
