#pragma once
/// @file single_rigid_body.h
/// @brief A quadruped as one rigid body with four massless feet (59.6, the centroidal model class
/// TOWR plans with): the base carries all the mass and inertia, each foot is a point that the
/// legs place anywhere inside a box around its nominal position in the base frame, and the
/// feet's contact forces are the only inputs. Newton–Euler in the world (linear) and body
/// (angular) frames:
///   m dv/dt = m g + sum_i f_i,   I dw/dt + w x I w = R^T sum_i (p_i - r) x f_i,
///   dr/dt = v,                   dR/dt = R hat(w).
/// Model only (constant parameters); the transcription and the plan are elsewhere, as
/// Pinocchio keeps model and data apart.

#include <Eigen/Core>
#include <array>
#include <string>

namespace footfall::cito {

/// The defaults are an ANYmal-like robot, after TOWR's ANYmal model (towr/models/anymal_model.h):
/// 29.5 kg, its inertia tensor, feet nominally 0.34 m ahead of / behind and 0.19 m beside the
/// centre of mass, 0.42 m below it, each free by 0.15, 0.1, 0.1 m.
struct SingleRigidBodyQuadruped {
  static constexpr int kFeet = 4;
  double mass = 29.5;  ///< kg
  /// kg m^2, body frame, about the centre of mass.
  Eigen::Matrix3d inertia = (Eigen::Matrix3d() << 0.946438, 0.000938112, -0.00595386,  //
                             0.000938112, 1.94478, -0.00146328,                        //
                             -0.00595386, -0.00146328, 2.01835)
                                .finished();
  /// Nominal foot positions in the base frame (m), in the order of foot_names.
  std::array<Eigen::Vector3d, kFeet> nominal_feet{Eigen::Vector3d(0.34, 0.19, -0.42), Eigen::Vector3d(0.34, -0.19, -0.42),
                                                  Eigen::Vector3d(-0.34, 0.19, -0.42),
                                                  Eigen::Vector3d(-0.34, -0.19, -0.42)};
  /// Half-size of each foot's kinematic box around its nominal position (m, base frame).
  Eigen::Vector3d max_deviation{0.15, 0.1, 0.1};
  std::array<std::string, kFeet> foot_names{"LF", "RF", "LH", "RH"};
  /// Mass of each foot of the physical counterpart (the MuJoCo referee's prismatic legs); the
  /// planning model treats the feet as massless.
  double foot_mass = 0.25;
};

}  // namespace footfall::cito
