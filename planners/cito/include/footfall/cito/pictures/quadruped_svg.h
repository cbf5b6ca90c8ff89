#pragma once
/// @file quadruped_svg.h
/// @brief A picture of a quadruped plan (plan.json's layout, quadruped_plan.h), the spatial
/// counterpart of svg.h's: where the base and the feet went, when each foot pushed and how hard.
///
/// One standalone SVG 1.1 file (no external resources), one world scale for both views:
///  - a header with model, status, strategy, solver, cost, iterations, solve time and the
///    plan's check (complementarity residual, dynamics residual, penetration, friction,
///    kinematic violation, stance slip, valid);
///  - a SIDE view (x–z, equal scale): the terrain along the base path's y (boxes as rectangles,
///    those off that line faint; the ground line when the terrain has ground), the base path,
///    the body at a few knots (up to half of SvgOptions::max_frames, rounded up: the nominal
///    feet's span in the base's x–z plane, rotated by R = Exp(theta), with its legs to the
///    feet) coloured early (blue) to late (red), the feet's paths, and where each impulse acts
///    (step k's at the foot's knot k+1) a marker with an arrow of its force (x and z);
///    the map is in <desc id="footfall-side-map">;
///  - a TOP view (x–y, equal scale): the terrain's boxes (stepping stones when it has no ground),
///    the base path with its heading (arrows at about 12 knots), the body at the same knots, the goal, each
///    foot's stance footholds (one circle per stance, id "footfall-foothold-<foot>-<step>" at the
///    foot's position at knot step + 1) and its swing paths thin; map in
///    <desc id="footfall-top-map">;
///  - a contact timeline, one row per foot (<g id="footfall-timeline-<foot>">), filled over the
///    steps [t_k, t_{k+1}] where the foot pushes: lambda_n > 1e-3 m g dt, the referee's
///    threshold; time map in <desc id="footfall-time-map">;
///  - forces per foot against time, held over each step: lambda_n/dt, and |F_t|/dt with the
///    cone's limit mu lambda_n/dt dashed (mu: SvgOptions::mu when given, else the spec's).
/// Degenerate plans (no knots, NaN entries, sizes that do not fit the layout) still give a valid
/// picture; what does not fit or is not finite is left out.

#include <string>

#include "footfall/cito/pictures/svg.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/quadruped_problem.h"

namespace footfall::cito {

/// SVG text of a quadruped plan's motion and contact schedule.
std::string RenderQuadrupedMotionSvg(const Plan& plan, const QuadrupedSpec& spec, const SvgOptions& options = {});

/// Writes RenderQuadrupedMotionSvg(...) to `path` atomically (path + ".tmp", then rename);
/// throws std::runtime_error naming the file.
void WriteQuadrupedMotionSvg(const Plan& plan, const QuadrupedSpec& spec, const SvgOptions& options,
                             const std::string& path);

}  // namespace footfall::cito
