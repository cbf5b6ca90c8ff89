#pragma once
/// @file svg.h
/// @brief A picture of a solved plan, for a person to see the discovered contact schedule.
///
/// One standalone SVG 1.1 file (no external resources):
///  - a header with model, status, strategy, solver, cost, iterations, solve time and the
///    independent check (complementarity violation, dynamics residual);
///  - the scene in world coordinates (equal x/z scale): the terrain profile, stick frames
///    of the robot at evenly spaced knots coloured from early (blue) to late (red), the
///    path of every contact point (10 samples a step, q linear between knots), a marker
///    where each impulse acts (step k's lambda_k acts at q_{k+1}: the plan's contact_point,
///    or EvaluateContact at q_{k+1}) with an arrow of its force, and the swept points of
///    the contacts and CollisionSegments closer than 5 cm to the terrain (red: inside);
///    the world-to-pixel map is in <desc id="footfall-scene-map">;
///  - four time plots sharing the time axis: phi(q_k) per contact at t_k (m); lambda_n/dt
///    (N), lambda_t/dt (N, with the limit +-mu lambda_n/dt dashed when SvgOptions::mu is
///    given) and the slip speed |t . J(q_{k+1}) v_{k+1}| (m/s, log scale) of step k, each
///    plotted at t_{k+1}; the contact phases (lambda_n > 1e-6 max lambda_n) shaded, and
///    slip above 1 cm/s while lambda_n > 0 marked as sliding in red.
/// Degenerate plans (no knots, all-zero impulses, NaN entries, sizes that do not match
/// the model) still give a valid picture; non-finite values are skipped.

#include <limits>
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
  /// Friction coefficient (CitoSpec::mu), for the friction limit +-mu lambda_n/dt in the
  /// friction plot; NaN: the limit is not drawn (a Plan does not carry mu).
  double mu = std::numeric_limits<double>::quiet_NaN();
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
