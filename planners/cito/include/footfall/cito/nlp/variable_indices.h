#pragma once
/// @file variable_indices.h
/// @brief The local variable lists of NLP blocks: index ranges of variable sets, joined.

#include <initializer_list>
#include <numeric>
#include <vector>

namespace footfall::cito {

/// first, first + 1, ..., first + count - 1.
inline std::vector<int> Range(int first, int count) {
  std::vector<int> v(count);
  std::iota(v.begin(), v.end(), first);
  return v;
}

/// The parts one after the other.
inline std::vector<int> Concat(std::initializer_list<std::vector<int>> parts) {
  std::vector<int> v;
  for (const auto& p : parts) v.insert(v.end(), p.begin(), p.end());
  return v;
}

}  // namespace footfall::cito
