#pragma once
/// @file features.h
/// @brief The feature vector of a CITO problem: what the nearest-neighbour
/// library compares (59.8.2: a warm start is only as good as the similarity
/// of the problem it came from).
///
/// Features, each divided by a scale so that one unit of distance means the
/// same physical change everywhere (docs/warmstart.md):
///   - initial state: q_0 (0.1 m or 0.1 rad per unit), v_0 (0.5 m/s per unit);
///     the horizontal base position q_0[0] is left out: a problem shifted
///     along x is the same problem (planar models: q[0] is the base x);
///   - goal: q_N - q_0 on the horizontal entry, q_N on the others (0.1 per unit),
///     v_N (0.5 per unit), free (null) entries as 0 (the signature tells them apart);
///   - terrain: the height at 9 points from x_0 - 0.25 m to x_0 + 1.75 m in
///     0.25 m steps, each 0.1 m / 3 per unit, so that raising the whole
///     profile by 0.1 m costs one unit;
///   - horizon T = N dt (0.1 s per unit) and friction mu (0.1 per unit).
/// Problems are only compared within one signature (model, friction model,
/// which boundary entries are fixed): a kd-tree per signature.

#include <Eigen/Core>
#include <string>

#include "footfall/cito/transcription/problem_file.h"

namespace footfall::warmstart {

/// Scaled features (see the file comment) of `problem`.
Eigen::VectorXd ProblemFeatures(const cito::ProblemDefinition& problem);

/// Which problems are comparable at all: model, friction model, and the
/// pattern of fixed / free boundary entries, e.g. "planar_hopper|cone|q0:11111|v0:11111|qN:10111|vN:11111|x:1".
std::string ProblemSignature(const cito::ProblemDefinition& problem);

/// Horizon T = N dt of a problem (s).
double Horizon(const cito::ProblemDefinition& problem);

}  // namespace footfall::warmstart
