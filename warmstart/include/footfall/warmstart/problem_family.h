#pragma once
/// @file problem_family.h
/// @brief Problem families: a set of CITO problems derived from one base problem file by
/// setting numbers addressed by paths into its YAML, over a grid or a random sample of
/// parameter values. What the trajectory library is built from and benchmarked on
/// (format: docs/warmstart_family.md).
///
///   base: hopper_platform_base.yaml        # relative to the family file
///   name: hopper_platform_library
///   grid:                                   # or  sample: {count: 12, seed: 3}
///     - name: height
///       set: {"terrain.boxes[0].height": 0} # path -> offset: the entry becomes value + offset
///       values: [0.2, 0.3, 0.4]             # (sample: range: [lo, hi])

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace footfall::warmstart {

/// @brief A bad family file: what() is "<file>: <field>: <message>".
class FamilyError : public std::runtime_error {
 public:
  FamilyError(std::string file, std::string field, const std::string& message)
      : std::runtime_error(file + ": " + field + ": " + message), file_(std::move(file)), field_(std::move(field)) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_, field_;
};

/// @brief One parameter of a family: the paths it sets and the values it takes.
struct FamilyParameter {
  std::string name;
  std::vector<std::pair<std::string, double>> set;  ///< path -> offset (entry = value + offset)
  std::vector<double> values;                       ///< grid mode
  double lo = 0.0, hi = 0.0;                        ///< sample mode: uniform in [lo, hi]
};

/// @brief A parsed family file.
struct ProblemFamily {
  std::string file;       ///< the family file (names it in errors)
  std::string name;
  std::string base_path;  ///< resolved base problem file
  std::string base_yaml;  ///< its text
  bool sample = false;    ///< false: the full grid (cartesian product, first parameter slowest)
  int count = 0;          ///< sample mode: number of problems
  unsigned seed = 0;      ///< sample mode: std::mt19937 seed
  std::vector<FamilyParameter> parameters;
};

/// @brief One expanded problem.
struct FamilyProblem {
  std::string label;         ///< "name=value,name=value" (unique within the family)
  std::string problem_yaml;  ///< the base problem with the paths set; parses with cito::ParseProblem
  std::vector<std::pair<std::string, double>> values;  ///< parameter name -> value
};

/// Parses family YAML text. `file` names it in errors; `base_dir` resolves a relative `base`.
/// Throws FamilyError.
ProblemFamily ParseFamily(const std::string& yaml_text, const std::string& file, const std::string& base_dir);
/// Reads and parses a family file (a missing file is a FamilyError naming it).
ProblemFamily LoadFamilyFile(const std::string& path);

/// All problems of the family. Sample values are rounded to 1e-4 (labels stay short and a
/// value read back from a label is the value solved). Every problem is checked with
/// cito::ParseProblem; a path that does not exist in the base, or a problem that does not
/// parse, is a FamilyError naming the field.
std::vector<FamilyProblem> ExpandFamily(const ProblemFamily& family);

/// Sets the number at `path` (e.g. "terrain.boxes[0].height", "final.contact_x[0][1]") in
/// YAML text; the entry must exist (a scalar or null). Throws std::invalid_argument naming
/// the first segment of the path that is missing.
std::string SetYamlPath(const std::string& yaml_text, const std::string& path, double value);

}  // namespace footfall::warmstart
