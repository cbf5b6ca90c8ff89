// Where the tests find problem files: the shipped examples (FOOTFALL_EXAMPLES, examples/) and the
// test fixtures (FOOTFALL_FIXTURES, tests/fixtures/: the Euler hoppers, recorded plans), both
// defined for every test by footfall_test (CMakeLists.txt).
#pragma once

#include <fstream>
#include <iterator>
#include <string>

namespace footfall::testing_support {

inline std::string Example(const std::string& name) { return std::string(FOOTFALL_EXAMPLES) + "/" + name; }
inline std::string Fixture(const std::string& name) { return std::string(FOOTFALL_FIXTURES) + "/" + name; }

/// The whole text of a problem file ("" if it cannot be read).
inline std::string TextOf(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}
inline std::string ExampleText(const std::string& name) { return TextOf(Example(name)); }
inline std::string FixtureText(const std::string& name) { return TextOf(Fixture(name)); }

}  // namespace footfall::testing_support
