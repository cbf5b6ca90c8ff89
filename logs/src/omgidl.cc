// The IDL subset parser and the classic-CDR decoder (omgidl.h).
#include "footfall/logs/omgidl.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <functional>
#include <set>

namespace footfall::logs {

struct IdlTypes::Type {
  enum class Kind { kBool, kOctet, kChar, kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64,
                    kFloat, kDouble, kString, kSequence, kStruct, kEnum };
  Kind kind = Kind::kInt32;
  std::string name;                      ///< struct or enum: its scoped name
  std::shared_ptr<const Type> element;   ///< sequence
  struct Member {
    std::string name;
    std::shared_ptr<const Type> type;
  };
  std::vector<Member> members;           ///< struct
  std::vector<std::string> enumerators;  ///< enum
};

namespace {

using Type = IdlTypes::Type;
using Kind = Type::Kind;

struct Token {
  std::string text;
  int line = 0;
};

std::vector<Token> Tokenize(const std::string& s) {
  std::vector<Token> out;
  int line = 1;
  for (size_t i = 0; i < s.size();) {
    const char c = s[i];
    if (c == '\n') ++line, ++i;
    else if (std::isspace(static_cast<unsigned char>(c))) ++i;
    else if (s.compare(i, 2, "//") == 0) {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (s.compare(i, 2, "/*") == 0) {
      const size_t end = s.find("*/", i + 2);
      if (end == std::string::npos) throw IdlError("line " + std::to_string(line) + ": unterminated comment");
      line += static_cast<int>(std::count(s.begin() + i, s.begin() + end, '\n'));
      i = end + 2;
    } else if (c == '#') {  // preprocessor lines (#include guards of other writers): skipped
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
      size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
      out.push_back({s.substr(i, j - i), line});
      i = j;
    } else if (s.compare(i, 2, "::") == 0) {
      out.push_back({"::", line});
      i += 2;
    } else if (c == '"') {
      const size_t end = s.find('"', i + 1);
      if (end == std::string::npos) throw IdlError("line " + std::to_string(line) + ": unterminated string literal");
      out.push_back({s.substr(i, end - i + 1), line});
      i = end + 1;
    } else {
      out.push_back({std::string(1, c), line});
      ++i;
    }
  }
  return out;
}

/// One named definition (const, typedef, enum, struct) as tokens, and the names it uses.
struct DefinitionText {
  std::string name, scope, text;
  std::set<std::string> uses;
};

class Parser {
 public:
  Parser(const std::string& text, std::map<std::string, std::shared_ptr<Type>>& types, std::vector<std::string>& order,
         std::vector<DefinitionText>* definitions = nullptr)
      : tokens_(Tokenize(text)), types_(types), order_(order), definitions_(definitions) {}

  void Definitions(const std::string& scope) {
    while (pos_ < tokens_.size() && Peek() != "}") Definition(scope);
  }
  bool AtEnd() const { return pos_ >= tokens_.size(); }

 private:
  const std::string& Peek() const {
    static const std::string end;
    return pos_ < tokens_.size() ? tokens_[pos_].text : end;
  }
  int Line() const { return pos_ < tokens_.size() ? tokens_[pos_].line : (tokens_.empty() ? 1 : tokens_.back().line); }
  [[noreturn]] void Fail(const std::string& what) const {
    throw IdlError("line " + std::to_string(Line()) + ": " + what);
  }
  std::string Next() {
    if (pos_ >= tokens_.size()) Fail("unexpected end of the IDL text");
    return tokens_[pos_++].text;
  }
  void Expect(const std::string& t) {
    const std::string got = Next();
    if (got != t) {
      --pos_;
      Fail("expected '" + t + "', found '" + got + "'");
    }
  }
  std::string Identifier() {
    const std::string t = Next();
    if (t.empty() || !(std::isalpha(static_cast<unsigned char>(t[0])) || t[0] == '_')) {
      --pos_;
      Fail("expected a name, found '" + t + "'");
    }
    return t;
  }
  void Annotations() {
    while (Peek() == "@") {
      Next();
      Identifier();
      if (Peek() == "(") {
        int depth = 0;
        do {
          const std::string t = Next();
          depth += t == "(" ? 1 : t == ")" ? -1 : 0;
        } while (depth > 0);
      }
    }
  }
  void Definition(const std::string& scope) {
    const size_t first = pos_;
    uses_.clear();
    Annotations();
    const std::string kw = Next();
    if (kw == "module") {
      const std::string name = Identifier();
      Expect("{");
      Definitions(scope + name + "::");
      Expect("}");
    } else if (kw == "struct") {
      auto t = std::make_shared<Type>();
      t->kind = Kind::kStruct;
      t->name = scope + Identifier();
      if (Peek() == ";") Fail("forward declarations are not supported");
      if (Peek() == ":") Fail("struct inheritance is not supported");
      Expect("{");
      while (Peek() != "}") {
        Annotations();
        auto member_type = TypeSpec(scope, 0);
        for (;;) {
          const std::string member = Identifier();
          if (Peek() == "[") Fail("arrays are not supported (member '" + member + "')");
          t->members.push_back({member, member_type});
          if (Peek() != ",") break;
          Next();
        }
        Expect(";");
      }
      Expect("}");
      if (t->members.empty()) Fail("struct " + t->name + " has no members");
      Define(t->name, t);
      order_.push_back(t->name);
    } else if (kw == "enum") {
      auto t = std::make_shared<Type>();
      t->kind = Kind::kEnum;
      t->name = scope + Identifier();
      Expect("{");
      while (Peek() != "}") {
        Annotations();
        const std::string e = Identifier();
        if (Peek() == "=") Fail("explicit enumerator values are not supported");
        t->enumerators.push_back(e);
        if (Peek() == ",") Next();
      }
      Expect("}");
      if (t->enumerators.empty()) Fail("enum " + t->name + " has no enumerators");
      Define(t->name, t);
    } else if (kw == "typedef") {
      auto t = TypeSpec(scope, 0);
      const std::string name = scope + Identifier();
      if (Peek() == "[") Fail("array typedefs are not supported");
      Define(name, std::const_pointer_cast<Type>(t));
    } else if (kw == "const") {
      TypeSpec(scope, 0);
      const std::string name = scope + Identifier();
      Expect("=");
      const std::string value = Next();
      if (!value.empty() && std::isdigit(static_cast<unsigned char>(value[0]))) {
        try {
          constants_[name] = std::stoull(value, nullptr, 0);
          defined_ = name;
        } catch (const std::exception&) {
          Fail("constant " + name + ": '" + value + "' is not an integer");
        }
      } else if (value.empty() || value[0] != '"') {
        Fail("constant " + name + ": only integer and string literals are supported");
      } else {
        defined_ = name;
      }
    } else if (kw == "union" || kw == "bitset" || kw == "bitmask" || kw == "interface" || kw == "map") {
      --pos_;
      Fail("'" + kw + "' is outside the supported IDL subset");
    } else {
      --pos_;
      Fail("unexpected '" + kw + "'");
    }
    Expect(";");
    if (definitions_ != nullptr && kw != "module") definitions_->push_back({defined_, scope, Join(first, pos_), uses_});
  }
  /// Tokens [from, to) as IDL text without comments: a line per member.
  std::string Join(size_t from, size_t to) const {
    std::string out;
    for (size_t i = from; i < to; ++i) {
      const std::string& t = tokens_[i].text;
      const std::string& prev = i > from ? tokens_[i - 1].text : "";
      const bool tight = i == from || prev == "@" || prev == "::" || prev == "<" || prev == "(" || t == "::" ||
                         t == ";" || t == "," || t == "<" || t == ">" || t == ")" || out.back() == '\n';
      if (!tight) out += ' ';
      out += t;
      if (t == ";" || t == "{") out += '\n';
    }
    return out;
  }
  void Define(const std::string& name, std::shared_ptr<Type> t) {
    if (types_.count(name)) Fail("'" + name + "' is defined twice");
    types_[name] = std::move(t);
    defined_ = name;
  }
  uint64_t Bound(const std::string& scope) {
    const std::string t = Next();
    if (!t.empty() && std::isdigit(static_cast<unsigned char>(t[0]))) {
      try {
        return std::stoull(t, nullptr, 0);
      } catch (const std::exception&) {
        Fail("bound '" + t + "' is not an integer");
      }
    }
    --pos_;
    return Referenced(constants_, scope, "bound '", "' is not a known integer constant");
  }
  /// The scoped name at the current token, looked up in `map` from `scope` and noted as used by the
  /// definition being parsed; fails with prefix + name + suffix if it is not there.
  template <class Map>
  const typename Map::mapped_type& Referenced(const Map& map, const std::string& scope, const char* prefix,
                                              const char* suffix) {
    const std::string name = ScopedName();
    const auto* entry = Resolve(map, scope, name);
    if (entry == nullptr) Fail(prefix + name + suffix);
    uses_.insert(entry->first);
    return entry->second;
  }
  /// `name` as IDL scoping finds it from `scope`: in that module, then in each enclosing one.
  template <class Map>
  static const typename Map::value_type* Resolve(const Map& map, std::string scope, const std::string& name) {
    for (;; scope = Outer(scope)) {
      if (auto it = map.find(scope + name); it != map.end()) return &*it;
      if (scope.empty()) return nullptr;
    }
  }
  std::string ScopedName() {
    std::string name;
    if (Peek() == "::") Next();
    name = Identifier();
    while (Peek() == "::") {
      Next();
      name += "::" + Identifier();
    }
    return name;
  }
  static std::string Outer(const std::string& scope) {  // "a::b::" -> "a::"
    if (scope.size() < 2) return "";
    const size_t p = scope.rfind("::", scope.size() - 3);
    return p == std::string::npos ? "" : scope.substr(0, p + 2);
  }
  static std::shared_ptr<const Type> Primitive(Kind k) {
    auto t = std::make_shared<Type>();
    t->kind = k;
    return t;
  }
  std::shared_ptr<const Type> TypeSpec(const std::string& scope, int depth) {
    if (depth > 32) Fail("types nested more than 32 deep");
    const std::string t = Next();
    if (t == "boolean") return Primitive(Kind::kBool);
    if (t == "octet" || t == "uint8") return Primitive(t == "octet" ? Kind::kOctet : Kind::kUInt8);
    if (t == "int8") return Primitive(Kind::kInt8);
    if (t == "char") return Primitive(Kind::kChar);
    if (t == "float") return Primitive(Kind::kFloat);
    if (t == "double") return Primitive(Kind::kDouble);
    if (t == "short" || t == "int16") return Primitive(Kind::kInt16);
    if (t == "uint16") return Primitive(Kind::kUInt16);
    if (t == "int32") return Primitive(Kind::kInt32);
    if (t == "uint32") return Primitive(Kind::kUInt32);
    if (t == "int64") return Primitive(Kind::kInt64);
    if (t == "uint64") return Primitive(Kind::kUInt64);
    if (t == "long") {
      if (Peek() == "double") Fail("long double is not supported");
      if (Peek() == "long") return Next(), Primitive(Kind::kInt64);
      return Primitive(Kind::kInt32);
    }
    if (t == "unsigned") {
      const std::string u = Next();
      if (u == "short") return Primitive(Kind::kUInt16);
      if (u == "long") {
        if (Peek() == "long") return Next(), Primitive(Kind::kUInt64);
        return Primitive(Kind::kUInt32);
      }
      --pos_;
      Fail("unexpected 'unsigned " + u + "'");
    }
    if (t == "string") {
      if (Peek() == "<") {
        Next();
        Bound(scope);
        Expect(">");
      }
      return Primitive(Kind::kString);
    }
    if (t == "wstring" || t == "wchar") {
      --pos_;
      Fail("wide characters are not supported");
    }
    if (t == "sequence") {
      Expect("<");
      auto s = std::make_shared<Type>();
      s->kind = Kind::kSequence;
      s->element = TypeSpec(scope, depth + 1);
      if (Peek() == ",") {
        Next();
        Bound(scope);
      }
      Expect(">");
      return s;
    }
    --pos_;
    return Referenced(types_, scope, "unknown type '", "'");
  }

  std::vector<Token> tokens_;
  size_t pos_ = 0;
  std::map<std::string, std::shared_ptr<Type>>& types_;
  std::vector<std::string>& order_;
  std::map<std::string, uint64_t> constants_;
  std::vector<DefinitionText>* definitions_;
  std::string defined_;        ///< the name the definition being parsed defines
  std::set<std::string> uses_;  ///< the names it uses
};

/// Reads classic CDR (omgidl.h) from one sample.
class CdrReader {
 public:
  explicit CdrReader(std::string_view bytes) : in_(bytes) {
    if (in_.size() < 4) throw IdlError("byte 0: " + std::to_string(in_.size()) + " bytes, less than the 4-byte encapsulation header");
    if (in_[0] != 0 || (in_[1] != 0 && in_[1] != 1))
      throw IdlError("byte 0: encapsulation " + Hex2(in_[0], in_[1]) +
                     " is not plain CDR (0x0000 big endian or 0x0001 little endian)");
    little_ = in_[1] == 1;
    pos_ = 4;
  }
  nlohmann::ordered_json Value(const Type& t, std::string& path) {
    switch (t.kind) {
      case Kind::kBool: {
        const uint8_t b = static_cast<uint8_t>(Take(1, 1, path)[0]);
        if (b > 1) Fail(path, "boolean " + std::to_string(b) + " is neither 0 nor 1");
        return b == 1;
      }
      case Kind::kOctet:
      case Kind::kUInt8:
      case Kind::kChar: return static_cast<uint8_t>(Take(1, 1, path)[0]);
      case Kind::kInt8: return static_cast<int8_t>(Take(1, 1, path)[0]);
      case Kind::kInt16: return static_cast<int16_t>(Int(2, path));
      case Kind::kUInt16: return static_cast<uint16_t>(Int(2, path));
      case Kind::kInt32: return static_cast<int32_t>(Int(4, path));
      case Kind::kUInt32: return static_cast<uint32_t>(Int(4, path));
      case Kind::kInt64: return static_cast<int64_t>(Int(8, path));
      case Kind::kUInt64: return Int(8, path);
      case Kind::kFloat: {
        const uint32_t bits = static_cast<uint32_t>(Int(4, path));
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
      }
      case Kind::kDouble: {
        const uint64_t bits = Int(8, path);
        double d;
        std::memcpy(&d, &bits, 8);
        return d;
      }
      case Kind::kString: {
        const uint64_t n = Int(4, path);
        if (n == 0) return "";
        const std::string_view s = Take(n, 1, path);
        if (s.back() != '\0') Fail(path, "string of " + std::to_string(n) + " bytes does not end in NUL");
        return std::string(s.substr(0, n - 1));
      }
      case Kind::kEnum: {
        const uint64_t v = Int(4, path);
        if (v >= t.enumerators.size())
          Fail(path, "enum " + t.name + " value " + std::to_string(v) + ": it has " + std::to_string(t.enumerators.size()));
        return t.enumerators[v];
      }
      case Kind::kSequence: {
        const uint64_t n = Int(4, path);
        // Every element takes at least one byte: a count beyond what is left cannot be right.
        if (n > in_.size() - pos_)
          Fail(path, "sequence of " + std::to_string(n) + " elements, only " + std::to_string(in_.size() - pos_) +
                         " bytes left");
        nlohmann::ordered_json a = nlohmann::ordered_json::array();
        const size_t keep = path.size();
        for (uint64_t i = 0; i < n; ++i) {
          path += "[" + std::to_string(i) + "]";
          a.push_back(Value(*t.element, path));
          path.resize(keep);
        }
        return a;
      }
      case Kind::kStruct: {
        nlohmann::ordered_json o = nlohmann::ordered_json::object();
        const size_t keep = path.size();
        for (const auto& m : t.members) {
          if (!path.empty()) path += ".";
          path += m.name;
          o[m.name] = Value(*m.type, path);
          path.resize(keep);
        }
        return o;
      }
    }
    return nullptr;
  }
  size_t left() const { return in_.size() - pos_; }

 private:
  static std::string Hex2(char a, char b) {
    char s[8];
    std::snprintf(s, sizeof s, "0x%02x%02x", static_cast<uint8_t>(a), static_cast<uint8_t>(b));
    return s;
  }
  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    throw IdlError((path.empty() ? std::string("sample") : path) + " (byte " + std::to_string(field_start_) + "): " + what);
  }
  std::string_view Take(uint64_t n, size_t align, const std::string& path) {
    const size_t aligned = 4 + ((pos_ - 4 + align - 1) / align) * align;  // alignment from the end of the header
    field_start_ = std::min(aligned, in_.size());
    if (aligned > in_.size() || n > in_.size() - aligned)
      Fail(path, "needs " + std::to_string(n) + " bytes, " + std::to_string(in_.size() - std::min(aligned, in_.size())) + " left");
    pos_ = aligned + n;
    return in_.substr(aligned, n);
  }
  uint64_t Int(size_t n, const std::string& path) {
    const std::string_view b = Take(n, n, path);
    uint64_t v = 0;
    for (size_t i = 0; i < n; ++i) {
      const uint64_t byte = static_cast<uint8_t>(b[little_ ? i : n - 1 - i]);
      v |= byte << (8 * i);
    }
    return v;
  }
  std::string_view in_;
  size_t pos_ = 0;
  size_t field_start_ = 0;  ///< where the field being read starts (for errors)
  bool little_ = true;
};

std::string Unrooted(const std::string& name) { return name.rfind("::", 0) == 0 ? name.substr(2) : name; }

}  // namespace

IdlTypes::IdlTypes(const std::string& idl_text) {
  Parser parser(idl_text, types_, struct_order_);
  parser.Definitions("");
  if (!parser.AtEnd()) throw IdlError("an unmatched '}'");
}
IdlTypes::~IdlTypes() = default;
IdlTypes::IdlTypes(IdlTypes&&) noexcept = default;
IdlTypes& IdlTypes::operator=(IdlTypes&&) noexcept = default;

bool IdlTypes::HasStruct(const std::string& name) const {
  auto it = types_.find(Unrooted(name));
  return it != types_.end() && it->second->kind == Kind::kStruct;
}

std::vector<std::string> IdlTypes::StructNames() const { return struct_order_; }

nlohmann::ordered_json IdlTypes::Decode(const std::string& name, std::string_view cdr) const {
  auto it = types_.find(Unrooted(name));
  if (it == types_.end() || it->second->kind != Kind::kStruct) throw IdlError("no struct '" + name + "' in the schema");
  CdrReader reader(cdr);
  std::string path;
  nlohmann::ordered_json out = reader.Value(*it->second, path);
  // Fast DDS pads a sample to a multiple of 4; more left over means the schema does not fit.
  if (reader.left() > 3) throw IdlError(name + ": " + std::to_string(reader.left()) + " bytes left after the last member");
  return out;
}

std::string IdlTextFor(const std::string& idl_text, const std::string& type_name) {
  std::map<std::string, std::shared_ptr<Type>> types;
  std::vector<std::string> order;
  std::vector<DefinitionText> definitions;
  Parser parser(idl_text, types, order, &definitions);
  parser.Definitions("");
  const std::string root = Unrooted(type_name);
  std::set<std::string> needed;
  std::function<void(const std::string&)> need = [&](const std::string& name) {
    if (!needed.insert(name).second) return;
    for (const auto& d : definitions)
      if (d.name == name)
        for (const auto& u : d.uses) need(u);
  };
  need(root);
  if (types.find(root) == types.end() || types.at(root)->kind != Kind::kStruct) throw IdlError("no struct '" + type_name + "' in the IDL text");
  // In source order (a definition follows what it uses), each run of one scope inside its modules.
  std::string out, open_scope;
  auto close = [&] {
    for (size_t p = 0; (p = open_scope.find("::", p)) != std::string::npos; p += 2) out += "};\n";
  };
  for (const auto& d : definitions) {
    if (!needed.count(d.name)) continue;
    if (d.scope != open_scope) {
      close();
      open_scope = d.scope;
      for (size_t p = 0, q; (q = d.scope.find("::", p)) != std::string::npos; p = q + 2) out += "module " + d.scope.substr(p, q - p) + " {\n";
    }
    out += d.text;
  }
  close();
  return out;
}

std::string EnumeratorWord(const std::string& enumerator) {
  const size_t p = enumerator.find('_');
  std::string w = p == std::string::npos ? enumerator : enumerator.substr(p + 1);
  std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return w;
}

}  // namespace footfall::logs
