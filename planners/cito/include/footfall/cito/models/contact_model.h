#pragma once
/// @file contact_model.h
/// @brief A planar robot with point contacts, as the CITO transcription sees it.
///
/// Model/data split in the manner of Pinocchio: a ContactModel is constant
/// (masses, geometry, limits); every evaluation writes into caller-owned
/// outputs. The dynamics are
///   M(q) dv/dt + h(q, v) = B u + sum_c J_c(q)^T f_c,
/// with nv == nq (planar: no quaternions), h = C(q, v) v + g(q).
/// Each term is available for T = double, AD1 and AD2 so that the NLP blocks
/// can be differentiated automatically.

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "footfall/cito/nlp/autodiff.h"

namespace footfall::cito {

template <class T>
using VecX = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <class T>
using MatX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

/// A line segment in the x–z plane, for drawing stick figures.
struct Segment {
  Eigen::Vector2d from, to;
  double width = 2.0;  ///< relative stroke width
};

#define FOOTFALL_CONTACT_MODEL_TERMS(T)                                                          \
  /** M(q): nq x nq. */                                                                          \
  virtual void MassMatrix(const T* q, MatX<T>& M) const = 0;                                     \
  /** h(q, v) = C(q, v) v + g(q): nq. */                                                         \
  virtual void Bias(const T* q, const T* v, VecX<T>& h) const = 0;                               \
  /** World (x, z) of contact point c (a sphere's centre, see contact_radius). */                 \
  virtual void ContactPoint(const T* q, int c, T* p) const = 0;                                  \
  /** d(contact point c)/dq: 2 x nq. */                                                          \
  virtual void ContactJacobian(const T* q, int c, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const = 0;

/// @brief Interface of every CITO model (bouncing ball, planar hopper, ...).
class ContactModel {
 public:
  virtual ~ContactModel() = default;
  virtual std::string name() const = 0;
  virtual int nq() const = 0;
  virtual int nu() const = 0;
  virtual int num_contacts() const = 0;
  /// Names of the coordinates and inputs, e.g. "x", "z", "pitch" (for files and errors).
  virtual std::vector<std::string> coordinate_names() const = 0;
  virtual std::vector<std::string> input_names() const = 0;
  /// B: nq x nu, generalized forces of the inputs.
  virtual Eigen::MatrixXd InputMatrix() const = 0;
  /// Position limits (nq each; +-inf where free) and input limits (nu each).
  virtual Eigen::VectorXd q_lower() const = 0;
  virtual Eigen::VectorXd q_upper() const = 0;
  virtual Eigen::VectorXd u_lower() const = 0;
  virtual Eigen::VectorXd u_upper() const = 0;
  virtual double total_mass() const = 0;
  /// Radius of contact c's sphere (m): its gap is the distance of ContactPoint to the
  /// terrain minus this (a ball's radius; 0 for a point foot).
  virtual double contact_radius(int /*c*/) const { return 0.0; }
  /// Points of the robot that must stay out of the terrain but carry no contact force (a
  /// leg's shank, a body's corners): ContactPoint(q, c) for c in [num_contacts(),
  /// num_contacts() + num_collision_points()), radius 0.
  virtual int num_collision_points() const { return 0; }
  /// The links that can touch the terrain, as segments at q, for the swept check of
  /// validation (sampled densely between knots).
  virtual std::vector<Segment> CollisionSegments(const double* /*q*/) const { return {}; }
  /// Mechanical energy T(q, v) + V(q) (J), for the energy report of a plan; NaN if unknown.
  virtual double Energy(const double* /*q*/, const double* /*v*/) const { return std::nan(""); }
  /// Stick figure at q, for SVG output.
  virtual std::vector<Segment> Draw(const double* q) const = 0;

  FOOTFALL_CONTACT_MODEL_TERMS(double)
  FOOTFALL_CONTACT_MODEL_TERMS(AD1)
  FOOTFALL_CONTACT_MODEL_TERMS(AD2)

  /// Names this model's terms for memos of their values (cito_blocks_detail::LastValue): unique
  /// per constructed model, unlike its address, which a later model may reuse. A copy keeps it,
  /// having the same terms (models do not change after construction).
  std::uint64_t instance_id() const { return instance_id_; }

 private:
  static std::uint64_t NextInstanceId() {
    static std::atomic<std::uint64_t> next{1};
    return next++;
  }
  std::uint64_t instance_id_ = NextInstanceId();
};

/// @brief Implements the per-scalar virtuals from templates of Derived:
/// MassMatrixT<T>, BiasT<T>, ContactPointT<T>, ContactJacobianT<T>.
template <class Derived>
class ContactModelBase : public ContactModel {
#define FOOTFALL_FORWARD_TERMS(T)                                                                          \
 public:                                                                                                   \
  void MassMatrix(const T* q, MatX<T>& M) const override { self().template MassMatrixT<T>(q, M); }        \
  void Bias(const T* q, const T* v, VecX<T>& h) const override { self().template BiasT<T>(q, v, h); }     \
  void ContactPoint(const T* q, int c, T* p) const override { self().template ContactPointT<T>(q, c, p); } \
  void ContactJacobian(const T* q, int c, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const override {       \
    self().template ContactJacobianT<T>(q, c, J);                                                          \
  }
  FOOTFALL_FORWARD_TERMS(double)
  FOOTFALL_FORWARD_TERMS(AD1)
  FOOTFALL_FORWARD_TERMS(AD2)
#undef FOOTFALL_FORWARD_TERMS
 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace footfall::cito
