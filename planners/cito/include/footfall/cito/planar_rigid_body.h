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

namespace footfall::cito {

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
/// `Eigen::Ref` so any `Eigen::VectorX<T>` (or a contiguous segment of one) can be passed.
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
    joints_.push_back(Joint{-1, false, {0, 0}, {1, 0}, 0, {0, 0}, 0});
    joints_.push_back(Joint{0, false, {0, 0}, {0, 1}, 0, {0, 0}, 0});
    joints_.push_back(Joint{1, true, {0, 0}, {0, 0}, base_mass, base_com, base_inertia});
    base_.name = "base";
    base_.mass = base_mass;
    base_.com = base_com;
    base_.inertia = base_inertia;
    UpdateDerivedData();
  }

  /// Appends a body. Its parent must already exist (-1 = base), so bodies are stored in
  /// topological order. Returns the body index (0-based among added bodies); the body's
  /// joint coordinate is q[3 + index].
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
    j.revolute = body.joint == PlanarJoint::kRevolute;
    j.origin = body.joint_origin;
    if (!j.revolute) {
      const double n = body.prismatic_axis.norm();
      if (!(n > 0)) throw std::invalid_argument("PlanarRigidBodyModel::AddBody: zero axis");
      j.axis = body.prismatic_axis / n;
    }
    j.mass = body.mass;
    j.com = body.com;
    j.inertia = body.inertia;
    joints_.push_back(j);
    bodies_.push_back(body);
    if (!j.revolute) bodies_.back().prismatic_axis = j.axis;
    UpdateDerivedData();
    return num_bodies() - 1;
  }

  /// Number of generalized coordinates: 3 + number of bodies. nv == nq.
  int nq() const { return static_cast<int>(joints_.size()); }
  /// Number of generalized velocities (== nq()).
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
  /// @param M  output, nq x nq, symmetric positive definite (if every body has inertia)
  template <class T>
  void MassMatrix(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
                  Eigen::MatrixX<T>& M) const {
    CheckSize(q.size(), "q");
    const int n = nq();
    std::vector<Frame<T>> fr(n);
    Kinematics<T>(q, fr);
    // Composite inertias: children have larger indices than their parents.
    for (int k = n - 1; k >= 0; --k) {
      const int p = joints_[k].parent;
      if (p >= 0) {
        fr[p].hx += fr[k].hx;
        fr[p].hz += fr[k].hz;
        fr[p].rot += fr[k].rot;
      }
    }
    M.resize(n, n);
    M.setZero();
    for (int k = 0; k < n; ++k) {
      const Frame<T>& f = fr[k];
      const double m = composite_mass_[k];
      // F = I^c_k S_k (planar spatial force).
      const T Fn = f.rot * f.sw + f.hz * f.sx - f.hx * f.sz;
      const T Fx = m * f.sx + f.sw * f.hz;
      const T Fz = m * f.sz - f.sw * f.hx;
      M(k, k) = f.sw * Fn + f.sx * Fx + f.sz * Fz;
      for (int j = joints_[k].parent; j >= 0; j = joints_[j].parent) {
        M(j, k) = fr[j].sw * Fn + fr[j].sx * Fx + fr[j].sz * Fz;
        M(k, j) = M(j, k);
      }
    }
  }

  /// Bias forces h = C(q, v)·v + g(q) by the RNEA with zero acceleration (gravity along -z).
  /// @param q  configuration, size nq
  /// @param v  generalized velocity, size nv
  /// @param h  output, size nv
  template <class T>
  void Bias(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
            const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& v,
            Eigen::VectorX<T>& h) const {
    Rnea<T>(q, v, nullptr, h);
  }

  /// Inverse dynamics tau = M(q)·a + h(q, v) by the RNEA (Featherstone §5.3).
  /// @param q    configuration, size nq
  /// @param v    generalized velocity, size nv
  /// @param a    generalized acceleration, size nv
  /// @param tau  output generalized forces, size nv
  template <class T>
  void InverseDynamics(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
                       const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& v,
                       const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& a,
                       Eigen::VectorX<T>& tau) const {
    CheckSize(a.size(), "a");
    Rnea<T>(q, v, &a, tau);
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
    const Link<T> f = ChainPose<T>(q, JointOfBodyChecked(body), nullptr);
    return Apply(f, p_body);
  }

  /// Jacobian of PointPosition with respect to q: 2 x nq. Since v = dq/dt it also maps
  /// v to the world velocity of the point. Columns of non-ancestor joints are zero.
  template <class T>
  Eigen::Matrix<T, 2, Eigen::Dynamic> PointJacobian(
      const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q, int body,
      const Eigen::Vector2d& p_body) const {
    CheckSize(q.size(), "q");
    const int k_body = JointOfBodyChecked(body);
    Eigen::Matrix<T, 2, Eigen::Dynamic> J(2, nq());
    J.setZero();
    const Link<T> f = ChainPose<T>(q, k_body, &J);  // writes the linear part of S_k
    const Eigen::Matrix<T, 2, 1> r = Apply(f, p_body);
    // Revolute column: S_k.lin + ω × r = (-j_z + r_z, j_x - r_x).
    for (int k : chains_[k_body]) {
      if (joints_[k].revolute) {
        J(0, k) += r(1);
        J(1, k) -= r(0);
      }
    }
    return J;
  }

  /// Kinetic energy ½ vᵀ M(q) v [J].
  template <class T>
  T KineticEnergy(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q,
                  const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& v) const {
    CheckSize(q.size(), "q");
    CheckSize(v.size(), "v");
    const int n = nq();
    std::vector<Frame<T>> fr(n);
    Kinematics<T>(q, fr);
    T twice_ke(0.0);
    for (int k = 0; k < n; ++k) {
      Frame<T>& f = fr[k];
      const int p = joints_[k].parent;
      f.vw = f.sw * v(k);
      f.vx = f.sx * v(k);
      f.vz = f.sz * v(k);
      if (p >= 0) {
        f.vw += fr[p].vw;
        f.vx += fr[p].vx;
        f.vz += fr[p].vz;
      }
      if (joints_[k].mass > 0 || joints_[k].inertia > 0) {
        // v·(I v) = ω (J ω + hz vx − hx vz) + vx (m vx + ω hz) + vz (m vz − ω hx).
        const double m = joints_[k].mass;
        twice_ke += f.rot * f.vw * f.vw + 2.0 * f.vw * (f.hz * f.vx - f.hx * f.vz) +
                    m * (f.vx * f.vx + f.vz * f.vz);
      }
    }
    return 0.5 * twice_ke;
  }

  /// Gravitational potential energy Σ m_i g z_com,i [J] (zero at z = 0).
  template <class T>
  T PotentialEnergy(const Eigen::Ref<const Eigen::VectorX<std::type_identity_t<T>>>& q) const {
    CheckSize(q.size(), "q");
    std::vector<Frame<T>> fr(nq());
    Kinematics<T>(q, fr);
    T sum_hz(0.0);
    for (const Frame<T>& f : fr) sum_hz += f.hz;
    return gravity_ * sum_hz;
  }

  /// World pose (x, z, θ) of every body frame for drawing: entry 0 is the base, entry
  /// 1 + i is added body i. Size 1 + num_bodies().
  std::vector<Pose2d> BodyPoses(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    CheckSize(q.size(), "q");
    const int n = nq();
    std::vector<Frame<double>> fr(n);
    Kinematics<double>(q, fr);
    std::vector<double> angle(n, 0.0);
    std::vector<Pose2d> poses;
    poses.reserve(1 + num_bodies());
    for (int k = 0; k < n; ++k) {
      const int p = joints_[k].parent;
      angle[k] = (p >= 0 ? angle[p] : 0.0) + (joints_[k].revolute ? q(k) : 0.0);
      if (k >= 2) poses.emplace_back(fr[k].x, fr[k].z, angle[k]);
    }
    return poses;
  }

 private:
  /// One 1-DoF joint of the internal tree (joint k drives q[k]) and the link it moves.
  struct Joint {
    int parent = -1;                    // parent joint, -1 = world
    bool revolute = true;
    Eigen::Vector2d origin{0, 0};       // joint position in the parent frame
    Eigen::Vector2d axis{0, 0};         // unit axis in the parent frame (prismatic)
    double mass = 0;
    Eigen::Vector2d com{0, 0};
    double inertia = 0;                 // about the COM
  };

  /// World pose of a link and the motion subspace of its joint.
  template <class T>
  struct Link {
    T c, s;          // cos, sin of the link angle
    T x, z;          // link-frame origin in world
    T sw, sx, sz;    // motion subspace S_k (world coordinates, reference point = origin)
  };

  /// Per-joint world-frame quantities (scratch, one per joint and call).
  template <class T>
  struct Frame : Link<T> {
    T hx, hz, rot;   // link inertia about the world origin: m·c_world, J_com + m|c_world|²
    T vw, vx, vz;    // spatial velocity
    T aw, ax, az;    // spatial acceleration
    T fn, fx, fz;    // spatial force
  };

  int JointOfBody(int body) const { return body + 3; }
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

  /// Pose of link k given its parent's pose (identity when p == nullptr) and S_k.
  template <class T>
  void ComposeJoint(const Link<T>* p, int k, const T& qk, Link<T>& f) const {
    using std::cos;
    using std::sin;
    const Joint& j = joints_[k];
    T jx, jz;  // joint origin in world
    if (p != nullptr) {
      jx = p->x + p->c * j.origin.x() + p->s * j.origin.y();
      jz = p->z - p->s * j.origin.x() + p->c * j.origin.y();
    } else {
      jx = T(j.origin.x());
      jz = T(j.origin.y());
    }
    if (j.revolute) {
      const T cq = cos(qk);
      const T sq = sin(qk);
      if (p != nullptr) {
        f.c = p->c * cq - p->s * sq;
        f.s = p->s * cq + p->c * sq;
      } else {
        f.c = cq;
        f.s = sq;
      }
      f.x = jx;
      f.z = jz;
      f.sw = T(1.0);
      f.sx = -jz;
      f.sz = jx;
    } else {
      if (p != nullptr) {
        f.c = p->c;
        f.s = p->s;
        f.sx = p->c * j.axis.x() + p->s * j.axis.y();
        f.sz = p->c * j.axis.y() - p->s * j.axis.x();
      } else {
        f.c = T(1.0);
        f.s = T(0.0);
        f.sx = T(j.axis.x());
        f.sz = T(j.axis.y());
      }
      f.sw = T(0.0);
      f.x = jx + qk * f.sx;
      f.z = jz + qk * f.sz;
    }
  }

  /// World position of a body-frame point given the link pose.
  template <class T>
  static Eigen::Matrix<T, 2, 1> Apply(const Link<T>& f, const Eigen::Vector2d& p) {
    Eigen::Matrix<T, 2, 1> r;
    r(0) = f.x + f.c * p.x() + f.s * p.y();
    r(1) = f.z - f.s * p.x() + f.c * p.y();
    return r;
  }

  /// Poses, motion subspaces and world inertias of all links.
  template <class T>
  void Kinematics(const Eigen::Ref<const Eigen::VectorX<T>>& q, std::vector<Frame<T>>& fr) const {
    for (int k = 0; k < nq(); ++k) {
      const int p = joints_[k].parent;
      Frame<T>& f = fr[k];
      ComposeJoint<T>(p >= 0 ? &fr[p] : nullptr, k, q(k), f);
      const Joint& j = joints_[k];
      if (j.mass > 0 || j.inertia > 0) {
        const Eigen::Matrix<T, 2, 1> cw = Apply(f, j.com);
        f.hx = j.mass * cw(0);
        f.hz = j.mass * cw(1);
        f.rot = j.inertia + j.mass * (cw(0) * cw(0) + cw(1) * cw(1));
      } else {
        f.hx = T(0.0);
        f.hz = T(0.0);
        f.rot = T(0.0);
      }
    }
  }

  /// Pose of link k composed along its ancestor chain only. If J != nullptr, writes the
  /// linear part (sx, sz) of S_a into column a of J for every ancestor a (k included).
  template <class T>
  Link<T> ChainPose(const Eigen::Ref<const Eigen::VectorX<T>>& q, int k,
                    Eigen::Matrix<T, 2, Eigen::Dynamic>* J) const {
    Link<T> buf[2];  // alternate between parent and child to avoid copies
    int cur = 0;
    const Link<T>* parent = nullptr;
    for (int a : chains_[k]) {
      Link<T>& f = buf[cur];
      ComposeJoint<T>(parent, a, q(a), f);
      if (J != nullptr) {
        (*J)(0, a) = f.sx;
        (*J)(1, a) = f.sz;
      }
      parent = &f;
      cur = 1 - cur;
    }
    return *parent;
  }

  /// RNEA in world coordinates; a == nullptr means zero acceleration.
  template <class T>
  void Rnea(const Eigen::Ref<const Eigen::VectorX<T>>& q,
            const Eigen::Ref<const Eigen::VectorX<T>>& v,
            const Eigen::Ref<const Eigen::VectorX<T>>* a, Eigen::VectorX<T>& tau) const {
    CheckSize(q.size(), "q");
    CheckSize(v.size(), "v");
    const int n = nq();
    std::vector<Frame<T>> fr(n);
    Kinematics<T>(q, fr);
    // Forward pass: v_k = v_p + S_k qd_k, a_k = a_p + S_k qdd_k + v_k × (S_k qd_k),
    // with v_root = 0 and a_root = -a_gravity = (0; 0, g).
    for (int k = 0; k < n; ++k) {
      Frame<T>& f = fr[k];
      const int p = joints_[k].parent;
      const T sqw = f.sw * v(k);  // S_k qd_k
      const T sqx = f.sx * v(k);
      const T sqz = f.sz * v(k);
      if (p >= 0) {
        const Frame<T>& fp = fr[p];
        f.vw = fp.vw + sqw;
        f.vx = fp.vx + sqx;
        f.vz = fp.vz + sqz;
        // Motion cross product (planar): m × m' = (0; ω S v' − ω' S v), S(a) = (a_z, −a_x).
        f.aw = fp.aw;
        f.ax = fp.ax + f.vw * sqz - sqw * f.vz;
        f.az = fp.az - f.vw * sqx + sqw * f.vx;
      } else {
        f.vw = sqw;
        f.vx = sqx;
        f.vz = sqz;
        f.aw = T(0.0);  // v_k × (S_k qd_k) = 0 for the first joint
        f.ax = T(0.0);
        f.az = T(gravity_);
      }
      if (a != nullptr) {
        const T& qdd = (*a)(k);
        f.aw += f.sw * qdd;
        f.ax += f.sx * qdd;
        f.az += f.sz * qdd;
      }
      const Joint& j = joints_[k];
      if (j.mass > 0 || j.inertia > 0) {
        const double m = j.mass;
        // I a and I v: (J ω + hz vx − hx vz ; m vx + ω hz, m vz − ω hx).
        const T in = f.rot * f.aw + f.hz * f.ax - f.hx * f.az;
        const T ix = m * f.ax + f.aw * f.hz;
        const T iz = m * f.az - f.aw * f.hx;
        const T mn = f.rot * f.vw + f.hz * f.vx - f.hx * f.vz;
        const T mx = m * f.vx + f.vw * f.hz;
        const T mz = m * f.vz - f.vw * f.hx;
        // Force cross product (planar): v ×* f = (vz fx − vx fz ; ω fz, −ω fx).
        f.fn = in + f.vz * mx - f.vx * mz;
        f.fx = ix + f.vw * mz;
        f.fz = iz - f.vw * mx;
      } else {
        f.fn = T(0.0);
        f.fx = T(0.0);
        f.fz = T(0.0);
      }
    }
    // Backward pass: tau_k = S_k · f_k, f_p += f_k.
    tau.resize(n);
    for (int k = n - 1; k >= 0; --k) {
      Frame<T>& f = fr[k];
      tau(k) = f.sw * f.fn + f.sx * f.fx + f.sz * f.fz;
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
