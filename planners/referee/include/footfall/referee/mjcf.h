#pragma once
/// @file mjcf.h
/// @brief The MuJoCo twin of a Footfall problem: robot and terrain as MJCF text, and the
/// loaded model with the map between Footfall's q and MuJoCo's qpos.
///
/// Geometry (docs/referee.md): Footfall's terrain is the Minkowski sum of sharp boxes shrunk
/// by the edge radius r and a disc of radius r; its phi is the distance of a contact point to
/// that rounded terrain (minus the ball radius). In MuJoCo the ground plane sits at z = -r,
/// each box is a sharp box shrunk by r, and every contact point carries a sphere of radius r
/// (the ball: R + r), so MuJoCo's sphere-to-geom distance is Footfall's phi exactly.
///
/// Kinematics: a PlanarRigidBodyModel becomes a tree whose root body carries slide x, slide z
/// and hinge pitch (axis 0 1 0: positive turns +z towards +x, as in planar_rigid_body.h); every
/// added body sits at its joint origin with one hinge (axis 0 1 0) or slide (its prismatic
/// axis), so qpos = 0 is coordinate 0 and qpos == q, qvel == v coordinate by coordinate
/// (through qpos_index / dof_index, since MuJoCo numbers joints depth-first).

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/models/planar_rigid_body.h"
#include "footfall/cito/transcription/cito_problem.h"

namespace footfall::referee {

/// The terrain's edge radius r [m]: the one place that names the core's accessor.
double TerrainEdgeRadius(const cito::Terrain& terrain);

/// @brief MuJoCo settings of the twin (defaults and reasons in docs/referee.md).
struct MjcfOptions {
  double timestep = 0.00025;         ///< s; the referee sets dt / ceil(dt / max_timestep)
  std::string solref = "0.001 5";    ///< contact and limit: time constant 1 ms, damping ratio 5 (inelastic)
  std::string solimp = "0.95 0.99 0.001 0.5 2";  ///< impedance close to 1: hard contact
  /// m: MuJoCo lists contacts up to this distance (geom margin) but, by an equal gap, leaves
  /// those with distance > 0 out of the solver: physics as with margin 0, and a foot resting
  /// a hair above the ground is still seen (tests use a large value to read open distances).
  double detection_distance = 0.001;
  double flat_edge_radius = 0.01;    ///< m; contact sphere radius when the terrain has no boxes
};

/// A point of a body that can touch the terrain (one per Footfall contact).
struct ContactSite {
  int body = -1;                      ///< PlanarRigidBodyModel body index (-1 = base)
  Eigen::Vector2d point{0, 0};        ///< in the body frame (x, z)
  double radius = 0.0;                ///< ContactModel::contact_radius: the ball's radius; 0 for a foot point
};

/// A collision shape of a link (not a Footfall contact): MuJoCo sees the link cut a corner.
struct LinkShape {
  enum class Kind { kCapsule, kBox } kind = Kind::kCapsule;
  int body = -1;
  Eigen::Vector2d from{0, 0}, to{0, 0};  ///< capsule segment in the body frame
  Eigen::Vector2d center{0, 0}, half{0, 0};  ///< box in the body frame (x, z half sizes)
  std::string name;
};

/// @brief What the MJCF writer needs of a robot: its tree, contact points and link shapes.
struct RobotDescription {
  std::string name;
  const cito::PlanarRigidBodyModel* tree = nullptr;  ///< null: a point mass (the ball)
  double point_mass = 0.0, gravity = 9.81;           ///< point mass only
  std::vector<ContactSite> contacts;                 ///< size num_contacts()
  std::vector<LinkShape> shapes;
};

/// Description of a supported model (bouncing_ball, planar_hopper); throws
/// std::invalid_argument naming the model otherwise. `edge_radius` sizes the link shapes.
RobotDescription DescribeRobot(const cito::ContactModel& model, double edge_radius);

/// MJCF text of robot + terrain + friction of a problem.
std::string BuildMjcf(const cito::ContactModel& model, const cito::CitoSpec& spec, const MjcfOptions& options = {});

/// Loads MJCF text from memory (MuJoCo's virtual file system; nothing touches the disk); throws
/// std::runtime_error with MuJoCo's message. The caller owns the model (mj_deleteModel).
mjModel* LoadMjcf(const std::string& xml);

/// @brief A loaded MuJoCo model and data, with the q <-> qpos map.
class MujocoTwin {
 public:
  /// Builds and loads the MJCF; throws std::runtime_error with MuJoCo's message.
  MujocoTwin(const cito::ContactModel& model, const cito::CitoSpec& spec, const MjcfOptions& options = {});
  ~MujocoTwin();
  MujocoTwin(const MujocoTwin&) = delete;
  MujocoTwin& operator=(const MujocoTwin&) = delete;

  mjModel* model() const { return m_; }
  mjData* data() const { return d_; }
  const std::string& xml() const { return xml_; }
  /// qpos address of Footfall coordinate i (size nq) and dof address (qvel) likewise.
  const std::vector<int>& qpos_index() const { return qpos_index_; }
  const std::vector<int>& dof_index() const { return dof_index_; }
  /// Geom id of contact c's sphere.
  int contact_geom(int c) const { return contact_geom_.at(c); }
  /// true if coordinate i is an angle (hinge), false for a length (slide).
  bool is_angle(int i) const { return is_angle_.at(i); }
  double edge_radius() const { return edge_radius_; }

  /// Writes q, v into qpos, qvel (sizes nq). A point foot's sphere (docs/referee.md) is set not
  /// turning in the world, as it is while it stands.
  void SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  Eigen::VectorXd q() const;
  Eigen::VectorXd v() const;
  /// true if MuJoCo's current contact list (of the last mj_forward / mj_step1) holds contact c's
  /// sphere at a distance <= max_distance.
  bool InContact(int c, double max_distance) const;
  /// Smallest contact distance in the current list (negative: penetration); +inf if none.
  double MinContactDistance() const;

 private:
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::string xml_;
  std::vector<int> qpos_index_, dof_index_, contact_geom_;
  std::vector<bool> is_angle_;
  /// Per point-foot sphere: its spin dof and the hinge dofs of the bodies above it.
  std::vector<std::pair<int, std::vector<int>>> spins_;
  double edge_radius_ = 0.0;
};

}  // namespace footfall::referee
