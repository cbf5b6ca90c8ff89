#pragma once
/// @file omgidl.h
/// @brief Decoding CDR samples to JSON against the OMG IDL text stored in an MCAP schema (schema
///        encoding "omgidl", message encoding "cdr"), without the generated types.
///
/// The IDL subset is the one idl/footfall.idl keeps to (its header says why): modules, `const`
/// integers, `typedef`, `enum`, final `struct`s whose members are primitives, `string`, `string<N>`,
/// `sequence<T>` / `sequence<T, N>`, enums, structs and typedefs; annotations (`@key`) are read and
/// ignored. Anything else (unions, arrays, maps, bitsets, @appendable/@mutable) is refused with the
/// line it is on.
///
/// The wire format is plain CDR as Fast DDS 2.9 writes it (XCDR1, final: OMG DDS-XTypes 1.3, 7.4.3.5
/// "Classic CDR"): a 4-byte encapsulation header (0x00 0x00 big endian, 0x00 0x01 little endian),
/// then the members in order, each primitive aligned to its size (8 for 64-bit types) counted from
/// the end of the header; strings as uint32 length including the NUL, then the bytes; sequences
/// as a uint32 count then the elements; enums as uint32. Every length is checked against the bytes
/// left; errors name the member path ("candidates[2].plan_json") and the byte offset.

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace footfall::logs {

/// @brief Bad IDL text or a sample that does not decode: the message says where.
class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// @brief The types of one IDL text, by fully scoped name ("footfall::msg::Job").
class IdlTypes {
 public:
  /// @throws IdlError naming the line of the first construct outside the subset.
  explicit IdlTypes(const std::string& idl_text);
  ~IdlTypes();
  IdlTypes(IdlTypes&&) noexcept;
  IdlTypes& operator=(IdlTypes&&) noexcept;

  /// True if `name` ("footfall::msg::Job" or "::footfall::msg::Job") is a struct of the text.
  bool HasStruct(const std::string& name) const;
  /// The struct names in the order they are defined.
  std::vector<std::string> StructNames() const;
  /// Decodes one CDR sample (encapsulation header included) of struct `name` to JSON: members in
  /// order, enums as their enumerator names, 64-bit integers as numbers.
  /// @throws IdlError naming the member and the byte offset if the bytes do not decode.
  nlohmann::ordered_json Decode(const std::string& name, std::string_view cdr) const;

  struct Type;  ///< (defined in omgidl.cc)

 private:
  std::map<std::string, std::shared_ptr<Type>> types_;  ///< scoped name -> struct, enum or typedef'd type
  std::vector<std::string> struct_order_;
};

/// The IDL text that defines struct `type_name` alone: its definition and every one it uses
/// (constants, typedefs, enums, structs), in their source order, inside their modules, without
/// comments. The recorder stores this as each channel's schema: Foxglove parses a schema per channel,
/// and the whole of footfall.idl (16 kB, mostly comments) in each of 12 schemas, twice (data section
/// and summary), made a short log four times its size.
/// @throws IdlError as IdlTypes, or if `type_name` is not a struct of the text.
std::string IdlTextFor(const std::string& idl_text, const std::string& type_name);

/// "SOLVE_SOLVED" -> "solved", "STRATEGY_RELAX" -> "relax": an enumerator's name without the prefix of
/// its enum, lower case (footfall.idl's enumerators are named PREFIX_WORD; the core's words are WORD).
std::string EnumeratorWord(const std::string& enumerator);

}  // namespace footfall::logs
