#pragma once
/// @file planar_rigid_body.h
/// @brief Header-only planar (x–z plane) rigid-body dynamics, templated on the scalar type.
///
/// The model is a kinematic tree of rigid links moving in the sagittal x–z plane,
/// rooted at a floating base. Every function that depends on the configuration is a
/// template over the scalar `T` and works for `double`, `AD1` and `AD2` (autodiff.h):
/// only +, -, *, /, sin and cos are applied to `T`, and no branch depends on a `T` value.
///
/// ## Conventions
/// - World frame: x forward, z up, gravity `-gravity` along z. The y axis completes a
///   right-handed frame (it points into the page when x is drawn to the right and z up).
/// - An angle θ (base pitch or a revolute joint angle) is a right-handed rotation about +y.
///   A body-frame vector p = (px, pz) maps to world as R(θ)·p with
///   @code
///     R(θ) = [ cos θ   sin θ ]
///            [-sin θ   cos θ ]
///   @endcode
///   so positive θ turns +z towards +x (clockwise in the usual drawing, x right / z up),
///   and a leg pointing down, (0, -l), swings towards -x.
/// - Generalized coordinates q (size nq): q[0..2] = (x, z, θ) of the floating base (origin
///   of the base frame in world and its pitch); q[3+i] = joint coordinate of added body i.
///   Generalized velocities are v = dq/dt (nv == nq), so (v[0], v[1]) is the world
///   velocity of the base origin and v[2] the pitch rate.
/// - A revolute body's frame origin sits at its joint; its angle is parent angle + q.
///   A prismatic body's frame origin is joint_origin + q·axis in the parent frame; its
///   angle equals the parent's.
///
/// ## Algorithms
/// The floating base is modeled as the chain "prismatic along world x, prismatic along
/// world z, revolute" whose last link carries the base inertia, so the whole model is a
/// tree of 1-DoF joints (joint k drives coordinate q[k]). Dynamics use planar spatial
/// vectors (the 3-D specialization of spatial algebra, Featherstone ch. 2): a motion
/// vector is (ω, vx, vz) and a force vector (n, fx, fz), where n is the moment about +y.
/// Everything is expressed in world coordinates with the world origin as reference
/// point, so no coordinate transforms between links are needed; the recurrences are the
/// ones of
/// - RNEA: R. Featherstone, "Rigid Body Dynamics Algorithms", Springer 2008, ch. 5
///   (§5.3, Table 5.1), with a_0 = -a_gravity to account for gravity;
/// - CRBA: same book, ch. 6 (§6.2, Table 6.2).

#include <Eigen/Core>

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "footfall/cito/nlp/autodiff.h"

namespace footfall::cito {

namespace planar_rigid_body_detail {

/// @brief Derivative-size bookkeeping for double and (nested) Eigen::AutoDiffScalar.
///
/// Eigen's AutoDiffScalar treats an empty derivative vector as "constant", but mixing
/// such a constant inside a compound expression with a non-empty one trips a size
/// assertion. All scalars of one evaluation are therefore made "coherent": every
/// derivative vector, at every nesting level, has the same size nd.
template <class T>
struct Coherence {
  static int Size(const T&) { return 0; }
  static bool Is(const T&, int) { return true; }
  static void Fix(T&, int) {}
  static T Constant(double value, int) { return T(value); }
};

template <class DerType>
struct Coherence<Eigen::AutoDiffScalar<DerType>> {
  using AD = Eigen::AutoDiffScalar<DerType>;
  using Inner = typename AD::Scalar;
  static int Size(const AD& x) {
    const int outer = static_cast<int>(x.derivatives().size());
    const int inner = Coherence<Inner>::Size(x.value());
    return outer > inner ? outer : inner;
  }
  static bool Is(const AD& x, int nd) {
    if (x.derivatives().size() != nd || !Coherence<Inner>::Is(x.value(), nd)) return false;
    for (int i = 0; i < nd; ++i) {
      if (!Coherence<Inner>::Is(x.derivatives()(i), nd)) return false;
    }
    return true;
  }
  static void Fix(AD& x, int nd) {
    Coherence<Inner>::Fix(x.value(), nd);
    const int size = static_cast<int>(x.derivatives().size());
    if (size == 0) {
      x.derivatives().resize(nd);
      for (int i = 0; i < nd; ++i) x.derivatives()(i) = Coherence<Inner>::Constant(0.0, nd);
    } else if (size != nd) {
      throw std::invalid_argument("PlanarRigidBodyModel: inconsistent derivative sizes");
    } else {
      for (int i = 0; i < nd; ++i) Coherence<Inner>::Fix(x.derivatives()(i), nd);
    }
  }
  static AD Constant(double value, int nd) {
    AD r;
    r.value() = Coherence<Inner>::Constant(value, nd);
    r.derivatives().resize(nd);
    for (int i = 0; i < nd; ++i) r.derivatives()(i) = Coherence<Inner>::Constant(0.0, nd);
    return r;
  }
};

/// @brief Read-only view of an input vector whose scalars all have nd derivatives; copies
/// (and zero-pads constants) only when the input is not already coherent.
template <class T>
class CoherentVector {
 public:
  CoherentVector(const Eigen::Ref<const Eigen::VectorX<T>>& x, int nd) : ref_(x) {
    for (Eigen::Index i = 0; i < x.size() && !copied_; ++i) {
      if (!Coherence<T>::Is(x(i), nd)) copied_ = true;
    }
    if (copied_) {
      copy_ = x;
      for (Eigen::Index i = 0; i < x.size(); ++i) Coherence<T>::Fix(copy_(i), nd);
    }
  }
  const T& operator()(Eigen::Index i) const { return copied_ ? copy_(i) : ref_.data()[i]; }

 private:
  const Eigen::Ref<const Eigen::VectorX<T>>& ref_;
  Eigen::VectorX<T> copy_;
  bool copied_ = false;
};

/// Largest derivative size found in the given vectors.
template <class T, class... Rest>
int DerivativeSize(const Eigen::Ref<const Eigen::VectorX<T>>& x, const Rest&... rest) {
  int nd = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const int s = Coherence<T>::Size(x(i));
    if (s > nd) nd = s;
  }
  if constexpr (sizeof...(Rest) > 0) {
    const int r = DerivativeSize<T>(rest...);
    if (r > nd) nd = r;
  }
  return nd;
}

}  // namespace planar_rigid_body_detail

/// @brief Joint type connecting a planar body to its parent.
enum class PlanarJoint {
  kRevolute,   ///< rotation about +y at the joint origin; q is the relative angle [rad]
  kPrismatic,  ///< translation along a unit axis fixed in the parent frame; q in [m]
};

/// @brief Description of one rigid link moving in the x–z plane.
///
/// All vectors are 2-D (x, z). Lengths in m, masses in kg, inertias in kg·m².
struct PlanarBody {
  std::string name;                      ///< for diagnostics and drawing only
  int parent = -1;                       ///< index of the parent body; -1 = floating base
  PlanarJoint joint = PlanarJoint::kRevolute;
  Eigen::Vector2d joint_origin{0, 0};    ///< joint position in the parent frame (x, z)
  Eigen::Vector2d prismatic_axis{0, -1}; ///< unit axis in the parent frame (prismatic only)
  double mass = 0;                       ///< link mass
  Eigen::Vector2d com{0, 0};             ///< center of mass in the body frame (x, z)
  double inertia = 0;                    ///< rotational inertia about the COM (about y)
};

/// @brief Planar floating-base rigid-body tree: kinematics, mass matrix, bias forces, energies.
///
/// Equations of motion (no contacts): M(q)·dv/dt + h(q, v) = B·u, with M = MassMatrix,
/// h = Bias = C(q, v)·v + g(q).
///
/// Templates: for functions with an output argument, `T` is deduced from that output
/// (e.g. `Eigen::MatrixX<AD1> M; model.MassMatrix(q_ad, M);`); for functions returning a
/// value, give `T` explicitly (e.g. `model.PointPosition<AD1>(q_ad, 0, p)`). Inputs are
/// `Eigen::Ref`, so any `Eigen::VectorX<T>` (or a contiguous segment of one) can be passed.
///
/// Autodiff inputs may mix seeded variables and constants (empty derivative vectors);
/// internally every scalar is padded to the common derivative size, and all outputs carry
/// derivative vectors of that size (zeros for constant entries).
///
/// Allocation per call: none once the per-thread scratch (19 scalars per joint and scalar type)
/// and the outputs have their size, except a copy of an input that mixes constants with
/// seeded variables.
class PlanarRigidBodyModel {
 public:
  /// Pose of one body in world for drawing: (x, z, θ) of the body-frame origin and angle.
  using Pose2d = Eigen::Vector3d;

  /// @param base_mass    mass of the floating base [kg], > 0
  /// @param base_com     COM of the base in the base frame (x, z) [m]
  /// @param base_inertia rotational inertia of the base about its COM [kg·m²], > 0
  /// @param gravity      magnitude of gravity along -z [m/s²]
  PlanarRigidBodyModel(double base_mass, Eigen::Vector2d base_com, double base_inertia,
                       double gravity = 9.81)
      : gravity_(gravity) {
    if (!(base_mass > 0) || !(base_inertia > 0)) {
      throw std::invalid_argument("PlanarRigidBodyModel: base mass and inertia must be > 0");
    }
    // Floating base = prismatic x, prismatic z (massless), revolute (carries the base).
    joints_.push_back(Joint{-1, Kind::kBaseX, {0, 0}, {1, 0}, 0, {0, 0}, 0});
    joints_.push_back(Joint{0, Kind::kBaseZ, {0, 0}, {0, 1}, 0, {0, 0}, 0});
    joints_.push_back(Joint{1, Kind::kRevolute, {0, 0}, {0, 0}, base_mass, base_com,
                            base_inertia});
    base_.name = "base";
    base_.mass = base_mass;
    base_.com = base_com;
    base_.inertia = base_inertia;
    UpdateDerivedData();
  }

  /// Appends a body. Its parent must already exist (-1 = base), so bodies are stored in
  /// topological order. Returns the body index (0-based among added bodies); the body's
  /// joint coordinate is q[3 + index]. A prismatic axis is normalized.
  int AddBody(const PlanarBody& body) {
    if (body.parent < -1 || body.parent >= num_bodies()) {
      throw std::invalid_argument("PlanarRigidBodyModel::AddBody: parent of '" + body.name +
                                  "' does not exist yet");
    }
    if (body.mass < 0 || body.inertia < 0) {
      throw std::invalid_argument("PlanarRigidBodyModel::AddBody: negative mass or inertia");
    }
    Joint j;
    j.parent = JointOfBody(body.parent);
    j.kind = body.joint == PlanarJoint::kRevolute ? Kind::kRevolute : Kind::kPrismatic;
    j.origin = body.joint_origin;
    if (j.kind == Kind::kPrismatic) {
      const double n = body.prismatic_axis.norm();
      if (!(n > 0)) throw std::invalid_argument("PlanarRigidBodyModel::AddBody: zero axis");
      j.axis = body.prismatic_axis / n;
    }
    j.mass = body.mass;
    j.com = body.com;
    j.inertia = body.inertia;
    joints_.push_back(j);
    bodies_.push_back(body);
    if (j.kind == Kind::kPrismatic) bodies_.back().prismatic_axis = j.axis;
    UpdateDerivedData();
    return num_bodies() - 1;
  }

  /// Number of generalized coordinates: 3 + number of bodies.
  int nq() const { return static_cast<int>(joints_.size()); }
  /// Number of generalized velocities (== nq(), v = dq/dt).
  int nv() const { return nq(); }
  /// Number of added bodies (the base not included).
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  /// Body description; index -1 returns the base (joint fields unused).
  const PlanarBody& body(int index) const { return index < 0 ? base_ : bodies_.at(index); }
  /// Sum of all masses including the base [kg].
  double total_mass() const { return total_mass_; }
  /// Gravity magnitude [m/s²] (acting along -z).
  double gravity() const { return gravity_; }

  /// Joint-space mass matrix by the composite-rigid-body algorithm (Featherstone §6.2).
  /// @param q  configuration, size nq
  /// @param M  output, nq x nq, symmetric, positive definite if every body has inertia
  template <class T>
  void MassMatrix(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
                  Eigen::MatrixX<T>& M) const {
    CheckSize(q.size(), "q");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q);
    const Input<T> qc(q, nd);
    std::vector<Frame<T>>& fr = Frames<T>();
    Kinematics<T>(qc, nd, fr);
    Crba<T>(fr, nd, M);
  }

  /// Bias forces h = C(q, v)·v + g(q) by the RNEA with zero acceleration (gravity along -z).
  /// @param q  configuration, size nq
  /// @param v  generalized velocity, size nv
  /// @param h  output, size nv
  template <class T>
  void Bias(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
            const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& v,
            Eigen::VectorX<T>& h) const {
    CheckSize(q.size(), "q");
    CheckSize(v.size(), "v");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q, v);
    const Input<T> qc(q, nd), vc(v, nd);
    std::vector<Frame<T>>& fr = Frames<T>();
    Kinematics<T>(qc, nd, fr);
    Rnea<T>(fr, vc, nullptr, nd, h);
  }

  /// MassMatrix and Bias together, sharing one kinematics pass (cheaper than both calls).
  template <class T>
  void MassMatrixAndBias(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
                         const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& v,
                         Eigen::MatrixX<T>& M, Eigen::VectorX<T>& h) const {
    CheckSize(q.size(), "q");
    CheckSize(v.size(), "v");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q, v);
    const Input<T> qc(q, nd), vc(v, nd);
    std::vector<Frame<T>>& fr = Frames<T>();
    Kinematics<T>(qc, nd, fr);
    Rnea<T>(fr, vc, nullptr, nd, h);  // before Crba, which overwrites the link inertias
    Crba<T>(fr, nd, M);
  }

  /// Inverse dynamics tau = M(q)·a + h(q, v) by the RNEA (Featherstone §5.3, Table 5.1).
  /// @param q    configuration, size nq
  /// @param v    generalized velocity, size nv
  /// @param a    generalized acceleration, size nv
  /// @param tau  output generalized forces, size nv
  template <class T>
  void InverseDynamics(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
                       const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& v,
                       const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& a,
                       Eigen::VectorX<T>& tau) const {
    CheckSize(q.size(), "q");
    CheckSize(v.size(), "v");
    CheckSize(a.size(), "a");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q, v, a);
    const Input<T> qc(q, nd), vc(v, nd), ac(a, nd);
    std::vector<Frame<T>>& fr = Frames<T>();
    Kinematics<T>(qc, nd, fr);
    Rnea<T>(fr, vc, &ac, nd, tau);
  }

  /// World position (x, z) of a point fixed in a body.
  /// @param q       configuration, size nq
  /// @param body    body index, -1 = base
  /// @param p_body  point in the body frame (x, z)
  template <class T>
  Eigen::Matrix<T, 2, 1> PointPosition(
      const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q, int body,
      const Eigen::Vector2d& p_body) const {
    CheckSize(q.size(), "q");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q);
    const Input<T> qc(q, nd);
    const Link<T> f = ChainPose<T>(qc, JointOfBodyChecked(body), nd, nullptr);
    return Apply<T>(f, p_body, nd);
  }

  /// Jacobian of PointPosition with respect to q: 2 x nq. Since v = dq/dt it also maps
  /// v to the world velocity of the point. Columns of non-ancestor joints are zero.
  template <class T>
  Eigen::Matrix<T, 2, Eigen::Dynamic> PointJacobian(
      const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q, int body,
      const Eigen::Vector2d& p_body) const {
    Eigen::Matrix<T, 2, Eigen::Dynamic> J;
    PointJacobian<T>(q, body, p_body, J);
    return J;
  }

  /// PointJacobian into J (resized to 2 x nq; no allocation when it has that size already)
  /// and, if `position` is given, PointPosition into it: one pass over the chain for both.
  template <class T>
  void PointJacobian(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q, int body,
                     const Eigen::Vector2d& p_body, Eigen::Matrix<T, 2, Eigen::Dynamic>& J,
                     Eigen::Matrix<T, 2, 1>* position = nullptr) const {
    CheckSize(q.size(), "q");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q);
    const Input<T> qc(q, nd);
    const int k_body = JointOfBodyChecked(body);
    J.resize(2, nq());
    J.setConstant(Const<T>(0.0, nd));
    const Link<T> f = ChainPose<T>(qc, k_body, nd, &J);  // writes the linear part of S_a
    const Eigen::Matrix<T, 2, 1> r = Apply<T>(f, p_body, nd);
    // Revolute column: S_a.lin + ω × r = (r_z - j_z, j_x - r_x), j = joint position.
    for (int a : chains_[k_body]) {
      if (joints_[a].kind == Kind::kRevolute) {
        J(0, a) += r(1);
        J(1, a) -= r(0);
      }
    }
    if (position != nullptr) *position = r;
  }

  /// Kinetic energy ½ vᵀ M(q) v [J].
  template <class T>
  T KineticEnergy(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
                  const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& v) const {
    CheckSize(q.size(), "q");
    CheckSize(v.size(), "v");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q, v);
    const Input<T> qc(q, nd), vc(v, nd);
    std::vector<Frame<T>>& fr = Frames<T>();
    Kinematics<T>(qc, nd, fr);
    return 0.5 * TwiceKineticEnergy<T>(fr, vc, nd);
  }

  /// Gravitational potential energy Σ m_i g z_com,i [J] (zero at z = 0).
  template <class T>
  T PotentialEnergy(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q) const {
    CheckSize(q.size(), "q");
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(q);
    const Input<T> qc(q, nd);
    std::vector<Frame<T>>& fr = Frames<T>();
    Kinematics<T>(qc, nd, fr);
    return gravity_ * SumHz<T>(fr, nd);
  }

  /// Lagrangian ½ vᵀ M(q) v − V(q) [J], the same number as KineticEnergy − PotentialEnergy
  /// from one kinematics pass instead of two. The kinematics depend on q alone, so they run on
  /// the scalar Tq of q and `lift` turns each of their results into a T (for jets over (q, v),
  /// Tq is a jet over q's directions only, and lift is Embedded: a third of the work at second
  /// order for the hopper).
  template <class T, class Tq, class Lift>
  T Lagrangian(const Eigen::Ref<const Eigen::VectorX<Tq>>& q, const Eigen::Ref<const Eigen::VectorX<T>>& v,
               Lift&& lift) const {
    static_assert(!std::is_same_v<T, Tq>, "Lagrangian: Tq is the smaller scalar of q");
    CheckSize(q.size(), "q");
    CheckSize(v.size(), "v");
    const int ndq = planar_rigid_body_detail::DerivativeSize<Tq>(q);
    const int nd = planar_rigid_body_detail::DerivativeSize<T>(v);
    const Input<Tq> qc(q, ndq);
    const Input<T> vc(v, nd);
    std::vector<Frame<Tq>>& frq = Frames<Tq>();
    Kinematics<Tq>(qc, ndq, frq);
    std::vector<Frame<T>>& fr = Frames<T>();
    for (int k = 0; k < nq(); ++k) {  // what Velocity, TwiceKineticEnergy and SumHz read
      fr[k].sx = lift(frq[k].sx);
      fr[k].sz = lift(frq[k].sz);
      fr[k].hx = lift(frq[k].hx);
      fr[k].hz = lift(frq[k].hz);
      fr[k].rot = lift(frq[k].rot);
    }
    return 0.5 * TwiceKineticEnergy<T>(fr, vc, nd) - gravity_ * SumHz<T>(fr, nd);
  }

  /// World pose (x, z, θ) of every body frame for drawing: entry 0 is the base, entry
  /// 1 + i is added body i. Size 1 + num_bodies(). (A revolute body's frame origin is
  /// its joint, so connecting parent and child origins draws the stick figure.)
  std::vector<Pose2d> BodyPoses(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    CheckSize(q.size(), "q");
    const int n = nq();
    const Input<double> qc(q, 0);
    std::vector<Frame<double>> fr(n);
    Kinematics<double>(qc, 0, fr);
    std::vector<double> angle(n, 0.0);
    std::vector<Pose2d> poses;
    poses.reserve(1 + num_bodies());
    for (int k = 0; k < n; ++k) {
      const int p = joints_[k].parent;
      angle[k] = (p >= 0 ? angle[p] : 0.0) + (joints_[k].kind == Kind::kRevolute ? q(k) : 0.0);
      if (k >= 2) poses.emplace_back(fr[k].x, fr[k].z, angle[k]);
    }
    return poses;
  }

 private:
  template <class T>
  using Input = planar_rigid_body_detail::CoherentVector<T>;

  /// Joint kinds of the internal tree. The motion subspace S_k (world coordinates,
  /// reference point = world origin) is (0; 1, 0), (0; 0, 1), (1; -j_z, j_x) with j the
  /// joint position, and (0; R_parent·axis), respectively.
  enum class Kind { kBaseX, kBaseZ, kRevolute, kPrismatic };

  /// One 1-DoF joint of the internal tree (joint k drives q[k]) and the link it moves.
  struct Joint {
    int parent = -1;                    // parent joint, -1 = world
    Kind kind = Kind::kRevolute;
    Eigen::Vector2d origin{0, 0};       // joint position in the parent frame
    Eigen::Vector2d axis{0, 0};         // unit axis in the parent frame (prismatic)
    double mass = 0;
    Eigen::Vector2d com{0, 0};
    double inertia = 0;                 // about the COM
  };

  /// World pose of a link and the linear part of its joint's motion subspace. The angular
  /// part of S_k is 1 for revolute joints and 0 otherwise.
  template <class T>
  struct Link {
    T c, s;    // cos, sin of the link angle
    T x, z;    // link-frame origin in world
    T sx, sz;  // linear part of S_k
  };

  /// Per-joint world-frame quantities (scratch, one per joint and call).
  template <class T>
  struct Frame : Link<T> {
    T hx, hz, rot;   // link inertia about the world origin: m·c_world, J_com + m|c_world|²
    T vw, vx, vz;    // spatial velocity (ω; velocity of the body point at the world origin)
    T qx, qz;        // linear part of S_k·qd_k
    T aw, ax, az;    // spatial acceleration
    T fn, fx, fz;    // spatial force (moment about +y at the world origin; force)
  };

  /// Constant of type T with nd zero derivatives (at every nesting level).
  template <class T>
  static T Const(double value, int nd) {
    return planar_rigid_body_detail::Coherence<T>::Constant(value, nd);
  }

  /// Per-joint scratch of one evaluation, kept per thread and scalar type so that calls do
  /// not allocate (jets of second order are kilobytes each). The model stays const and
  /// shareable between threads; no member function using it calls another one that does.
  template <class T>
  std::vector<Frame<T>>& Frames() const {
    thread_local std::vector<Frame<T>> frames;
    frames.resize(nq());
    return frames;
  }

  bool HasInertia(int k) const { return joints_[k].mass > 0 || joints_[k].inertia > 0; }
  static int JointOfBody(int body) { return body + 3; }
  int JointOfBodyChecked(int body) const {
    if (body < -1 || body >= num_bodies()) {
      throw std::out_of_range("PlanarRigidBodyModel: body index out of range");
    }
    return JointOfBody(body);
  }
  void CheckSize(Eigen::Index size, const char* what) const {
    if (size != nq()) {
      throw std::invalid_argument(std::string("PlanarRigidBodyModel: wrong size of ") + what);
    }
  }

  void UpdateDerivedData() {
    const int n = nq();
    composite_mass_.assign(n, 0.0);
    for (int k = 0; k < n; ++k) composite_mass_[k] = joints_[k].mass;
    for (int k = n - 1; k >= 0; --k) {
      if (joints_[k].parent >= 0) composite_mass_[joints_[k].parent] += composite_mass_[k];
    }
    total_mass_ = composite_mass_[0];
    chains_.assign(n, {});
    for (int k = 0; k < n; ++k) {
      const int p = joints_[k].parent;
      if (p >= 0) chains_[k] = chains_[p];
      chains_[k].push_back(k);
    }
  }

  /// (x, z) = R(θ)·p for the link's rotation, skipping products with zero components.
  template <class T>
  static void Rotate(const Link<T>& f, const Eigen::Vector2d& p, int nd, T& x, T& z) {
    if (p.x() != 0 && p.y() != 0) {
      x = f.c * p.x() + f.s * p.y();
      z = f.c * p.y() - f.s * p.x();
    } else if (p.x() != 0) {
      x = f.c * p.x();
      z = f.s * (-p.x());
    } else if (p.y() != 0) {
      x = f.s * p.y();
      z = f.c * p.y();
    } else {
      x = Const<T>(0.0, nd);
      z = x;
    }
  }

  /// World position of a body-frame point given the link pose.
  template <class T>
  static Eigen::Matrix<T, 2, 1> Apply(const Link<T>& f, const Eigen::Vector2d& p, int nd) {
    Eigen::Matrix<T, 2, 1> r(f.x, f.z);
    if (p.x() != 0 || p.y() != 0) {
      T dx, dz;
      Rotate<T>(f, p, nd, dx, dz);
      r(0) += dx;
      r(1) += dz;
    }
    return r;
  }

  /// Links 0..2 of the floating base: prismatic along world x, along world z, revolute.
  template <class T>
  void BaseLink(int k, const Input<T>& q, int nd, Link<T>& f) const {
    using std::cos;
    using std::sin;
    const T zero = Const<T>(0.0, nd);
    const T one = Const<T>(1.0, nd);
    f.x = q(0);
    if (k == 0) {
      f.z = zero;
      f.sx = one;
      f.sz = zero;
    } else {
      f.z = q(1);
      if (k == 1) {
        f.sx = zero;
        f.sz = one;
      } else {
        f.sx = -q(1);
        f.sz = q(0);
      }
    }
    if (k == 2) {
      f.c = cos(q(2));
      f.s = sin(q(2));
    } else {
      f.c = one;
      f.s = zero;
    }
  }

  /// Pose of link k >= 3 and the linear part of S_k, given its parent link p.
  template <class T>
  void ComposeJoint(const Link<T>& p, int k, const T& qk, int nd, Link<T>& f) const {
    using std::cos;
    using std::sin;
    const Joint& j = joints_[k];
    // Joint position in world: p + R_p·origin.
    const Eigen::Matrix<T, 2, 1> jw = Apply<T>(p, j.origin, nd);
    if (j.kind == Kind::kRevolute) {
      const T cq = cos(qk);
      const T sq = sin(qk);
      f.c = p.c * cq - p.s * sq;  // R(θ_p + q) = R(θ_p) R(q)
      f.s = p.s * cq + p.c * sq;
      f.x = jw(0);
      f.z = jw(1);
      f.sx = -jw(1);
      f.sz = jw(0);
    } else {
      f.c = p.c;
      f.s = p.s;
      Rotate<T>(p, j.axis, nd, f.sx, f.sz);  // world axis
      f.x = jw(0) + qk * f.sx;
      f.z = jw(1) + qk * f.sz;
    }
  }

  /// Poses, motion subspaces and world inertias of all links.
  template <class T>
  void Kinematics(const Input<T>& q, int nd, std::vector<Frame<T>>& fr) const {
    for (int k = 0; k < nq(); ++k) {
      Frame<T>& f = fr[k];
      if (k < 3) {
        BaseLink<T>(k, q, nd, f);
      } else {
        ComposeJoint<T>(fr[joints_[k].parent], k, q(k), nd, f);
      }
      const Joint& j = joints_[k];
      if (HasInertia(k)) {
        const Eigen::Matrix<T, 2, 1> cw = Apply<T>(f, j.com, nd);
        f.hx = j.mass * cw(0);
        f.hz = j.mass * cw(1);
        f.rot = j.inertia + j.mass * (cw(0) * cw(0) + cw(1) * cw(1));
      } else {
        f.hx = Const<T>(0.0, nd);
        f.hz = f.hx;
        f.rot = f.hx;
      }
    }
  }

  /// Pose of link k composed along its ancestor chain only. If J != nullptr, writes the
  /// linear part (sx, sz) of S_a into column a of J for every ancestor a (k included).
  template <class T>
  Link<T> ChainPose(const Input<T>& q, int k, int nd,
                    Eigen::Matrix<T, 2, Eigen::Dynamic>* J) const {
    Link<T> buf[2];  // alternate between parent and child to avoid copies
    BaseLink<T>(2, q, nd, buf[0]);
    if (J != nullptr) {
      (*J)(0, 0) = Const<T>(1.0, nd);
      (*J)(1, 1) = (*J)(0, 0);
      (*J)(0, 2) = buf[0].sx;
      (*J)(1, 2) = buf[0].sz;
    }
    int cur = 0;
    for (int a : chains_[k]) {
      if (a < 3) continue;
      ComposeJoint<T>(buf[cur], a, q(a), nd, buf[1 - cur]);
      cur = 1 - cur;
      if (J != nullptr) {
        (*J)(0, a) = buf[cur].sx;
        (*J)(1, a) = buf[cur].sz;
      }
    }
    return buf[cur];
  }

  /// S_k · (n; fx, fz).
  template <class T>
  T SDot(const Frame<T>& f, int k, const T& n, const T& fx, const T& fz) const {
    switch (joints_[k].kind) {
      case Kind::kBaseX:
        return fx;
      case Kind::kBaseZ:
        return fz;
      case Kind::kRevolute:
        return n + f.sx * fx + f.sz * fz;
      case Kind::kPrismatic:
        break;
    }
    return f.sx * fx + f.sz * fz;
  }

  /// vᵀ M v from the kinematics (sets the link velocities).
  template <class T>
  T TwiceKineticEnergy(std::vector<Frame<T>>& fr, const Input<T>& v, int nd) const {
    T twice_ke = Const<T>(0.0, nd);
    for (int k = 0; k < nq(); ++k) {
      Frame<T>& f = fr[k];
      Velocity<T>(fr, k, v(k), nd);
      if (HasInertia(k)) {
        // v·(I v) = ω (J ω + hz vx − hx vz) + vx (m vx + ω hz) + vz (m vz − ω hx).
        const double m = joints_[k].mass;
        twice_ke += f.rot * f.vw * f.vw + 2.0 * f.vw * (f.hz * f.vx - f.hx * f.vz) +
                    m * (f.vx * f.vx + f.vz * f.vz);
      }
    }
    return twice_ke;
  }

  /// Σ m_i z_com,i from the kinematics.
  template <class T>
  T SumHz(const std::vector<Frame<T>>& fr, int nd) const {
    T sum_hz = Const<T>(0.0, nd);
    for (int k = 0; k < nq(); ++k) {
      if (HasInertia(k)) sum_hz += fr[k].hz;
    }
    return sum_hz;
  }

  /// v_k = v_parent + S_k qd_k (also stores the linear part of S_k qd_k).
  template <class T>
  void Velocity(std::vector<Frame<T>>& fr, int k, const T& qd, int nd) const {
    Frame<T>& f = fr[k];
    const Kind kind = joints_[k].kind;
    if (kind == Kind::kBaseX) {  // the first joint: v_parent = 0
      f.qx = qd;
      f.qz = Const<T>(0.0, nd);
      f.vw = f.qz;
      f.vx = qd;
      f.vz = f.qz;
      return;
    }
    const Frame<T>& p = fr[joints_[k].parent];
    if (kind == Kind::kBaseZ) {
      f.qx = Const<T>(0.0, nd);
      f.qz = qd;
      f.vw = p.vw;
      f.vx = p.vx;
      f.vz = p.vz + qd;
      return;
    }
    f.qx = f.sx * qd;
    f.qz = f.sz * qd;
    f.vw = kind == Kind::kRevolute ? T(p.vw + qd) : p.vw;
    f.vx = p.vx + f.qx;
    f.vz = p.vz + f.qz;
  }

  /// CRBA from the kinematics; overwrites the link inertias with composite inertias.
  template <class T>
  void Crba(std::vector<Frame<T>>& fr, int nd, Eigen::MatrixX<T>& M) const {
    const int n = nq();
    // Composite inertias: children have larger indices than their parents.
    for (int k = n - 1; k > 0; --k) {
      Frame<T>& p = fr[joints_[k].parent];
      p.hx += fr[k].hx;
      p.hz += fr[k].hz;
      p.rot += fr[k].rot;
    }
    const T zero = Const<T>(0.0, nd);
    M.resize(n, n);
    M.setConstant(zero);
    T Fn = zero, Fx = zero, Fz = zero;
    for (int k = 0; k < n; ++k) {
      const Frame<T>& f = fr[k];
      const double m = composite_mass_[k];
      // F = I^c_k S_k with I (ω; vx, vz) = (J ω + hz vx − hx vz ; m vx + ω hz, m vz − ω hx).
      switch (joints_[k].kind) {
        case Kind::kBaseX:
          Fn = f.hz;
          Fx = Const<T>(m, nd);
          Fz = zero;
          break;
        case Kind::kBaseZ:
          Fn = -f.hx;
          Fx = zero;
          Fz = Const<T>(m, nd);
          break;
        case Kind::kRevolute:
          Fn = f.rot + f.hz * f.sx - f.hx * f.sz;
          Fx = m * f.sx + f.hz;
          Fz = m * f.sz - f.hx;
          break;
        case Kind::kPrismatic:
          Fn = f.hz * f.sx - f.hx * f.sz;
          Fx = m * f.sx;
          Fz = m * f.sz;
          break;
      }
      // M(j, k) = S_j · F for j = k and every ancestor j of k.
      M(k, k) = SDot<T>(f, k, Fn, Fx, Fz);
      for (int j = joints_[k].parent; j >= 0; j = joints_[j].parent) {
        M(j, k) = SDot<T>(fr[j], j, Fn, Fx, Fz);
        M(k, j) = M(j, k);
      }
    }
  }

  /// RNEA from the kinematics in world coordinates; a == nullptr means zero acceleration.
  template <class T>
  void Rnea(std::vector<Frame<T>>& fr, const Input<T>& v, const Input<T>* a, int nd,
            Eigen::VectorX<T>& tau) const {
    const int n = nq();
    // Forward pass: v_k = v_p + S_k qd_k, a_k = a_p + S_k qdd_k + v_k × (S_k qd_k),
    // with v_root = 0 and a_root = -a_gravity = (0; 0, g).
    for (int k = 0; k < n; ++k) {
      Frame<T>& f = fr[k];
      const Kind kind = joints_[k].kind;
      Velocity<T>(fr, k, v(k), nd);
      if (kind == Kind::kBaseX) {
        f.aw = Const<T>(0.0, nd);
        f.ax = a != nullptr ? (*a)(k) : f.aw;
        f.az = Const<T>(gravity_, nd);
      } else if (kind == Kind::kBaseZ) {
        // v_1 × (S_1 qd_1) = 0 because the base translation does not rotate.
        const Frame<T>& p = fr[joints_[k].parent];
        f.aw = p.aw;
        f.ax = p.ax;
        f.az = a != nullptr ? T(p.az + (*a)(k)) : p.az;
      } else {
        const Frame<T>& p = fr[joints_[k].parent];
        // Planar motion cross product m × m' = (0; ω S v' − ω' S v), S(a) = (a_z, −a_x),
        // with m = v_k and m' = S_k qd_k = (qd or 0; qx, qz).
        f.aw = p.aw;
        f.ax = p.ax + f.vw * f.qz;
        f.az = p.az - f.vw * f.qx;
        if (kind == Kind::kRevolute) {
          f.ax -= v(k) * f.vz;
          f.az += v(k) * f.vx;
        }
        if (a != nullptr) {
          const T& qdd = (*a)(k);
          if (kind == Kind::kRevolute) f.aw += qdd;
          f.ax += f.sx * qdd;
          f.az += f.sz * qdd;
        }
      }
      if (HasInertia(k)) {
        const double m = joints_[k].mass;
        // f = I a + v ×* (I v), I (ω; vx, vz) = (J ω + hz vx − hx vz ; m vx + ω hz, m vz − ω hx).
        const T in = f.rot * f.aw + f.hz * f.ax - f.hx * f.az;
        const T ix = m * f.ax + f.aw * f.hz;
        const T iz = m * f.az - f.aw * f.hx;
        const T mx = m * f.vx + f.vw * f.hz;  // linear momentum; the angular part of I v
        const T mz = m * f.vz - f.vw * f.hx;  // does not enter v ×* (I v) in the plane
        // Planar force cross product: v ×* f = (vz fx − vx fz ; ω fz, −ω fx).
        f.fn = in + f.vz * mx - f.vx * mz;
        f.fx = ix + f.vw * mz;
        f.fz = iz - f.vw * mx;
      } else {
        f.fn = Const<T>(0.0, nd);
        f.fx = f.fn;
        f.fz = f.fn;
      }
    }
    // Backward pass: tau_k = S_k · f_k, f_p += f_k.
    tau.resize(n);
    for (int k = n - 1; k >= 0; --k) {
      const Frame<T>& f = fr[k];
      tau(k) = SDot<T>(f, k, f.fn, f.fx, f.fz);
      const int p = joints_[k].parent;
      if (p >= 0) {
        fr[p].fn += f.fn;
        fr[p].fx += f.fx;
        fr[p].fz += f.fz;
      }
    }
  }

  double gravity_;
  double total_mass_ = 0;
  PlanarBody base_;
  std::vector<PlanarBody> bodies_;
  std::vector<Joint> joints_;              // size nq; joints 0..2 form the floating base
  std::vector<double> composite_mass_;     // subtree mass per joint
  std::vector<std::vector<int>> chains_;   // per joint: ancestors root-first, itself last
};

}  // namespace footfall::cito
