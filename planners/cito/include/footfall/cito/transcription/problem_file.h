#pragma once
/// @file problem_file.h
/// @brief CITO problem files (YAML): model, horizon, terrain, friction,
/// boundary conditions, costs and solver settings. The format is documented
/// in docs/problem_file.md; every field error names the field.

#include <memory>
#include <stdexcept>
#include <string>

#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/mpcc/complementarity.h"
#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/nlp/solver.h"
#include "footfall/cito/transcription/quadruped_problem.h"

namespace footfall::cito {

/// @brief A bad problem file or request: `field()` is the dotted path, e.g. "horizon.steps";
/// `what()` is "<field>: <message>".
class ProblemError : public std::runtime_error {
 public:
  ProblemError(std::string field, std::string message)
      : std::runtime_error(field + ": " + message), field_(std::move(field)), message_(std::move(message)) {}
  const std::string& field() const { return field_; }
  /// What is wrong, without the field.
  const std::string& message() const { return message_; }

 private:
  std::string field_;
  std::string message_;
};

/// @brief How to solve: strategy, backend and their settings.
struct SolveSettings {
  ComplementarityMethod strategy = ComplementarityMethod::kRelaxation;
  std::string backend = "ipopt";
  SolverOptions nlp;
  ContinuationOptions continuation;
  PlanTolerances tolerances;
};

/// @brief A parsed problem file: a planar model (`model`, `spec`) or the single-rigid-body
/// quadruped (`quadruped`; docs/quadruped.md), whose transcription is its own.
struct ProblemDefinition {
  /// The planar model; null for the quadruped.
  std::shared_ptr<const ContactModel> model;
  /// The planar instance; for the quadruped only its name, steps, dt and mu are set (what the
  /// pipeline reads of any problem).
  CitoSpec spec;
  SolveSettings settings;
  /// model: quadruped; null for a planar model.
  std::shared_ptr<const QuadrupedSpec> quadruped;

  /// The problem file's `model`.
  const std::string& model_name() const { return spec.model; }
};

/// Limits that reject absurd sizes before any allocation.
inline constexpr int kMaxSteps = 2000;
inline constexpr int kMaxDecisionVariables = 200000;
/// Every number of a problem file is within +-kMaxMagnitude (docs/problem_file.md): 1e308 would
/// run for minutes or end "ipopt status -13". Tighter ranges of single fields come on top.
inline constexpr double kMaxMagnitude = 1e6;

/// Parses YAML text; `source` names it in errors. Throws ProblemError.
ProblemDefinition ParseProblem(const std::string& yaml_text, const std::string& source = "problem");
/// Reads and parses a file; a missing or unreadable file is a ProblemError naming it.
ProblemDefinition LoadProblemFile(const std::string& path);

/// The problem text with `contact.phases` set to `phases` (the phase-based variant, 59.9), or
/// removed when `phases` is empty (contact-implicit): how the gateway derives a fixed-schedule
/// variant of a request from a discovered gait, and a discovering one from a given gait (which also
/// drops `solver.initial_guess: footholds`, a given gait's start). Comments are not kept. Throws ProblemError("problem", ...) if the text is not a YAML mapping.
std::string WithContactPhases(const std::string& yaml_text, const std::vector<std::vector<double>>& phases);
/// Whether the text gives `contact.phases` (false for text that does not parse).
bool HasContactPhases(const std::string& yaml_text);

/// Empty if `model` admits the cold-start shape, else why not (InitialGuessShape::kFlight needs
/// a floating base x, z with actuators); the parser and footfall-solve --initial-guess say it.
std::string InitialGuessShapeError(const ContactModel& model, InitialGuessShape shape);

/// Builds a model by name ("bouncing_ball", "planar_hopper") with parameter overrides
/// given as YAML text of a mapping (may be empty). Throws ProblemError.
std::shared_ptr<const ContactModel> MakeModel(const std::string& name, const std::string& parameters_yaml = "");

}  // namespace footfall::cito
