#pragma once
/// @file svg.h
/// @brief A picture of a solved plan, for a person to see the discovered contact schedule.
///
/// One standalone SVG 1.1 file (no external resources):
///  - a header with model, status, strategy, solver, cost, iterations, solve time and the
///    independent check (complementarity violation, dynamics residual);
///  - the scene in world coordinates (equal x/z scale): the terrain profile, stick frames
///    of the robot at evenly spaced knots coloured from early (blue) to late (red), the
///    path of every contact point, and dots on the ground where a contact is active
///    (lambda_n > 1e-6 max lambda_n);
///  - two time plots sharing the time axis: phi(t) per contact (m) and lambda_n(t)/dt per
///    contact (the average normal force over the step, N), with the contact phases shaded.
/// Degenerate plans (no knots, all-zero impulses, NaN entries, sizes that do not match
/// the model) still give a valid picture; non-finite values are skipped.

#include <string>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/terrain/terrain.h"

namespace footfall::cito {

/// @brief Appearance of the motion picture.
struct SvgOptions {
  int width = 1000;      ///< picture width in px (at least 320 is used); the height follows the content
  int max_frames = 12;   ///< most stick frames drawn (evenly spaced knots, first and last included); 0: none
  std::string title;     ///< heading; empty: "<model>: <status>"
};

/// SVG text of the plan's motion and contact schedule.
std::string RenderMotionSvg(const Plan& plan, const ContactModel& model, const Terrain& terrain,
                            const SvgOptions& options = {});

/// Writes RenderMotionSvg(...) to `path` atomically (path + ".tmp", then rename);
/// throws std::runtime_error naming the file.
void WriteMotionSvg(const Plan& plan, const ContactModel& model, const Terrain& terrain, const SvgOptions& options,
                    const std::string& path);
/// Same with default options.
void WriteMotionSvg(const Plan& plan, const ContactModel& model, const Terrain& terrain, const std::string& path);

}  // namespace footfall::cito
