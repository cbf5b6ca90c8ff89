#include "footfall/referee/mjcf.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "footfall/cito/models/bouncing_ball.h"
#include "footfall/cito/models/planar_biped.h"
#include "footfall/cito/models/planar_hopper.h"

namespace footfall::referee {

double TerrainEdgeRadius(const cito::Terrain& terrain) { return terrain.edge_radius(); }

namespace {

using cito::PlanarBody;
using cito::PlanarJoint;
using cito::PlanarRigidBodyModel;

// The free-turning sphere of a point foot (contact_geoms): rolling friction in units of mu r
// (10: the rolling torque takes 1 % of the elliptic cone), and a sphere light enough to add
// nothing to the leg's dynamics (its mass stays in the plan's foot).
constexpr double kRollingFrictionPerMuR = 10.0;
constexpr double kFootSphereMass = 1e-3, kFootSphereInertia = 1e-12, kFootSpinArmature = 1e-6;

// Box edges at the hopper's body, as PlanarHopper::Draw draws it (0.36 m x 0.14 m).
constexpr double kHopperBodyHalfWidth = 0.18, kHopperBodyHalfHeight = 0.07;

int BodyNamed(const PlanarRigidBodyModel& tree, const std::string& name) {
  for (int i = 0; i < tree.num_bodies(); ++i)
    if (tree.body(i).name == name) return i;
  throw std::invalid_argument("referee: the model has no body named '" + name + "'");
}

std::string Num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}
std::string Vec3(double x, double y, double z) { return Num(x) + " " + Num(y) + " " + Num(z); }
std::string XZ(const Eigen::Vector2d& p) { return Vec3(p.x(), 0.0, p.y()); }

double Radius(const cito::ContactModel& model, const cito::CitoSpec& spec, const MjcfOptions& options) {
  (void)model;
  return spec.terrain.boxes().empty() ? options.flat_edge_radius : TerrainEdgeRadius(spec.terrain);
}

}  // namespace

RobotDescription DescribeRobot(const cito::ContactModel& model, double r) {
  RobotDescription d;
  d.name = model.name();
  if (const auto* ball = dynamic_cast<const cito::BouncingBall*>(&model)) {
    d.point_mass = ball->parameters().mass;
    d.gravity = ball->parameters().gravity;
    d.contacts.push_back(ContactSite{-1, {0.0, 0.0}, ball->contact_radius(0)});
    return d;
  }
  if (const auto* hopper = dynamic_cast<const cito::PlanarHopper*>(&model)) {
    const auto& p = hopper->parameters();
    d.tree = &hopper->rigid_body_model();
    d.gravity = d.tree->gravity();
    const int thigh = BodyNamed(*d.tree, "thigh"), foot = BodyNamed(*d.tree, "foot");
    d.contacts.push_back(ContactSite{foot, {0.0, 0.0}, hopper->contact_radius(0)});
    // The prismatic leg as two capsules of radius r whose union is the segment hip..foot for
    // every leg length in [leg_min, leg_max]: one on the thigh from the hip down to
    // leg_min - 2r, one on the foot from 2r above the foot up to leg_max - leg_min + 2r (it may
    // reach up to leg_max - 2 leg_min + 2r above the hip, inside the body box). Both stop 2r
    // short of the foot point so that the foot sphere is the only shape touching the ground
    // when the foot stands (no duplicate contacts there).
    if (!(p.leg_min > 2 * r)) throw std::invalid_argument("referee: leg_min must exceed twice the edge radius");
    LinkShape upper;
    upper.body = thigh;
    upper.from = {0.0, 0.0};
    upper.to = {0.0, -(p.leg_min - 2 * r)};
    upper.name = "thigh_leg";
    LinkShape lower;
    lower.body = foot;
    lower.from = {0.0, 2 * r};
    lower.to = {0.0, p.leg_max - p.leg_min + 2 * r};
    lower.name = "foot_leg";
    // The body box shrunk by r (the terrain is shrunk by r): its faces are exact, its corners
    // are within (sqrt(2) - 1) r of the drawn box's.
    LinkShape box;
    box.kind = LinkShape::Kind::kBox;
    box.body = -1;
    box.center = {0.0, 0.0};
    box.half = {kHopperBodyHalfWidth - r, kHopperBodyHalfHeight - r};
    box.name = "body";
    d.shapes = {upper, lower, box};
    return d;
  }
  if (const auto* biped = dynamic_cast<const cito::PlanarBiped*>(&model)) {
    const auto& p = biped->parameters();
    d.tree = &biped->rigid_body_model();
    d.gravity = d.tree->gravity();
    if (!(p.shin_length > 2 * r)) throw std::invalid_argument("referee: shin_length must exceed twice the edge radius");
    // Each leg as two capsules of radius r, hip to knee and knee to 2r short of the foot, so
    // that the foot sphere is the only shape touching the ground when the foot stands (as the
    // hopper's leg). The torso stays above the hips and gets no shape.
    const int shins[2] = {cito::PlanarBiped::kShinLeft, cito::PlanarBiped::kShinRight};
    const int thighs[2] = {cito::PlanarBiped::kThighLeft, cito::PlanarBiped::kThighRight};
    const char* sides[2] = {"left", "right"};
    for (int leg = 0; leg < 2; ++leg) {  // contact `leg` is that leg's foot
      d.contacts.push_back(ContactSite{shins[leg], {0.0, -p.shin_length}, biped->contact_radius(leg)});
      LinkShape thigh;
      thigh.body = thighs[leg];
      thigh.from = {0.0, 0.0};
      thigh.to = {0.0, -p.thigh_length};
      thigh.name = std::string("thigh_") + sides[leg];
      LinkShape shin;
      shin.body = shins[leg];
      shin.from = {0.0, 0.0};
      shin.to = {0.0, -(p.shin_length - 2 * r)};
      shin.name = std::string("shin_") + sides[leg];
      d.shapes.push_back(thigh);
      d.shapes.push_back(shin);
    }
    return d;
  }
  throw std::invalid_argument("referee: no MuJoCo twin for model '" + model.name() + "'");
}

std::string BuildMjcf(const cito::ContactModel& model, const cito::CitoSpec& spec, const MjcfOptions& options) {
  const double r = Radius(model, spec, options);
  if (!(r > 0)) throw std::invalid_argument("referee: the terrain's edge radius must be positive");
  const RobotDescription robot = DescribeRobot(model, r);
  const std::vector<std::string> names = model.coordinate_names();
  const Eigen::VectorXd ql = model.q_lower(), qu = model.q_upper();

  std::ostringstream x;
  x << "<mujoco model=\"footfall_" << robot.name << "\">\n";
  x << " <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\"/>\n";
  x << " <option timestep=\"" << Num(options.timestep) << "\" gravity=\"0 0 " << Num(-robot.gravity)
    << "\" cone=\"elliptic\" integrator=\"Euler\"/>\n";
  x << " <default>\n";
  x << "  <geom contype=\"1\" conaffinity=\"0\" condim=\"3\" friction=\"" << Num(spec.mu) << " 0 0\" solref=\""
    << options.solref << "\" solimp=\"" << options.solimp << "\" margin=\"" << Num(options.detection_distance)
    << "\" gap=\"" << Num(options.detection_distance) << "\"/>\n";
  x << "  <joint damping=\"0\" armature=\"0\" frictionloss=\"0\" solreflimit=\"" << options.solref
    << "\" solimplimit=\"" << options.solimp << "\"/>\n";
  x << " </default>\n";
  x << " <worldbody>\n";
  // Terrain: the rounded terrain minus a disc of radius r.
  if (spec.terrain.has_ground())
    x << "  <geom name=\"ground\" type=\"plane\" pos=\"0 0 " << Num(-r)
      << "\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\"/>\n";
  for (size_t i = 0; i < spec.terrain.boxes().size(); ++i) {
    const cito::TerrainBox& b = spec.terrain.boxes()[i];
    const double x0 = b.x_min + r, x1 = b.x_max - r, top = b.height - r, bottom = std::min(-1.0, b.height - 1.0) - r;
    if (!(x1 > x0) || !(top > bottom))
      throw std::invalid_argument("referee: terrain box " + std::to_string(i) + " is narrower than its rounding");
    x << "  <geom name=\"box" << i << "\" type=\"box\" pos=\"" << Vec3((x0 + x1) / 2, 0.0, (top + bottom) / 2)
      << "\" size=\"" << Vec3((x1 - x0) / 2, 1.0, (top - bottom) / 2) << "\" contype=\"0\" conaffinity=\"1\"/>\n";
  }
  auto limits = [&](int i) { return " range=\"" + Num(ql[i]) + " " + Num(qu[i]) + "\""; };
  auto contact_geoms = [&](int body, const std::string& indent) {
    for (size_t c = 0; c < robot.contacts.size(); ++c) {
      const ContactSite& s = robot.contacts[c];
      if (s.body != body) continue;
      if (s.radius > 0) {  // the ball: a sphere that is the body itself
        x << indent << "<geom name=\"contact" << c << "\" type=\"sphere\" size=\"" << Num(s.radius + r)
          << "\" pos=\"" << XZ(s.point) << "\"/>\n";
        continue;
      }
      // A point foot. The sphere of radius r that makes MuJoCo's distance Footfall's phi would,
      // fixed to the leg, roll as the leg turns in stance: its contact moves r per radian (1 cm/s
      // at 1 rad/s), where a point foot pivots about a fixed point. So the sphere turns freely on
      // its own frictionless hinge, and rolling friction (condim 6, larger than mu r) holds it
      // still on the ground: the leg pivots about the sphere's centre, Footfall's foot point.
      const double roll = kRollingFrictionPerMuR * spec.mu * r;
      x << indent << "<body name=\"foot" << c << "\" pos=\"" << XZ(s.point) << "\">\n";
      x << indent << " <joint name=\"foot" << c << "_spin\" type=\"hinge\" axis=\"0 1 0\" armature=\""
        << Num(kFootSpinArmature) << "\"/>\n";
      x << indent << " <inertial pos=\"0 0 0\" mass=\"" << Num(kFootSphereMass) << "\" diaginertia=\""
        << Vec3(kFootSphereInertia, kFootSphereInertia, kFootSphereInertia) << "\"/>\n";
      x << indent << " <geom name=\"contact" << c << "\" type=\"sphere\" size=\"" << Num(r)
        << "\" condim=\"6\" friction=\"" << Num(spec.mu) << " " << Num(roll) << " " << Num(roll) << "\"/>\n";
      x << indent << "</body>\n";
    }
    for (const LinkShape& s : robot.shapes) {
      if (s.body != body) continue;
      if (s.kind == LinkShape::Kind::kCapsule) {
        x << indent << "<geom name=\"" << s.name << "\" type=\"capsule\" size=\"" << Num(r) << "\" fromto=\""
          << XZ(s.from) << " " << XZ(s.to) << "\"/>\n";
      } else {
        x << indent << "<geom name=\"" << s.name << "\" type=\"box\" pos=\"" << XZ(s.center) << "\" size=\""
          << Vec3(s.half.x(), 0.05, s.half.y()) << "\"/>\n";
      }
    }
  };
  // Rotational inertia about y is the one that acts; MuJoCo wants all three positive.
  auto inertial = [&](const Eigen::Vector2d& com, double mass, double inertia, const std::string& indent) {
    const double I = std::max(inertia, 1e-9);
    x << indent << "<inertial pos=\"" << XZ(com) << "\" mass=\"" << Num(mass) << "\" diaginertia=\""
      << Vec3(I, I, I) << "\"/>\n";
  };
  if (robot.tree == nullptr) {
    x << "  <body name=\"ball\">\n";
    x << "   <joint name=\"" << names[0] << "\" type=\"slide\" axis=\"1 0 0\"" << limits(0) << "/>\n";
    x << "   <joint name=\"" << names[1] << "\" type=\"slide\" axis=\"0 0 1\"" << limits(1) << "/>\n";
    const double R = robot.contacts[0].radius;
    inertial({0.0, 0.0}, robot.point_mass, 0.4 * robot.point_mass * R * R, "   ");
    contact_geoms(-1, "   ");
    x << "  </body>\n";
  } else {
    const PlanarRigidBodyModel& tree = *robot.tree;
    std::vector<std::vector<int>> children(tree.num_bodies() + 1);
    for (int i = 0; i < tree.num_bodies(); ++i) children[tree.body(i).parent + 1].push_back(i);
    std::function<void(int, const std::string&)> write_body = [&](int i, const std::string& indent) {
      const PlanarBody& b = tree.body(i);
      const std::string in = indent + " ";
      if (i < 0) {
        x << indent << "<body name=\"base\">\n";
        x << in << "<joint name=\"" << names[0] << "\" type=\"slide\" axis=\"1 0 0\"" << limits(0) << "/>\n";
        x << in << "<joint name=\"" << names[1] << "\" type=\"slide\" axis=\"0 0 1\"" << limits(1) << "/>\n";
        x << in << "<joint name=\"" << names[2] << "\" type=\"hinge\" axis=\"0 1 0\"" << limits(2) << "/>\n";
      } else {
        x << indent << "<body name=\"" << (b.name.empty() ? "body" + std::to_string(i) : b.name) << "\" pos=\""
          << XZ(b.joint_origin) << "\">\n";
        const int qi = 3 + i;
        if (b.joint == PlanarJoint::kRevolute)
          x << in << "<joint name=\"" << names[qi] << "\" type=\"hinge\" axis=\"0 1 0\"" << limits(qi) << "/>\n";
        else
          x << in << "<joint name=\"" << names[qi] << "\" type=\"slide\" axis=\"" << XZ(b.prismatic_axis) << "\""
            << limits(qi) << "/>\n";
      }
      // The point feet's spheres (contact_geoms) carry a little of the body's mass at the foot
      // point; the body keeps the rest, so that mass, centre of mass and inertia are Footfall's.
      double mass = b.mass, inertia = b.inertia;
      Eigen::Vector2d com = b.com;
      for (const ContactSite& site : robot.contacts) {
        if (site.body != i || site.radius > 0 || !(mass > 2 * kFootSphereMass)) continue;
        const double rest = mass - kFootSphereMass;
        const Eigen::Vector2d moved = (mass * com - kFootSphereMass * site.point) / rest;
        inertia -= rest * (moved - com).squaredNorm() + kFootSphereMass * (site.point - com).squaredNorm() +
                   kFootSphereInertia;
        mass = rest;
        com = moved;
      }
      inertial(com, std::max(mass, 1e-9), inertia, in);
      contact_geoms(i, in);
      for (int child : children[i + 1]) write_body(child, in);
      x << indent << "</body>\n";
    };
    write_body(-1, "  ");
  }
  x << " </worldbody>\n";
  // Actuators: input a drives the one coordinate its column of B selects, with gear 1.
  const Eigen::MatrixXd B = model.InputMatrix();
  const Eigen::VectorXd ul = model.u_lower(), uu = model.u_upper();
  const std::vector<std::string> inputs = model.input_names();
  if (B.cols() > 0) {
    x << " <actuator>\n";
    for (int a = 0; a < B.cols(); ++a) {
      int joint = -1;
      for (int i = 0; i < B.rows(); ++i) {
        if (B(i, a) == 0.0) continue;
        if (B(i, a) != 1.0 || joint >= 0)
          throw std::invalid_argument("referee: input '" + inputs[a] + "' is not one coordinate with gear 1");
        joint = i;
      }
      if (joint < 0) throw std::invalid_argument("referee: input '" + inputs[a] + "' drives nothing");
      x << "  <motor name=\"" << inputs[a] << "\" joint=\"" << names[joint] << "\" gear=\"1\" ctrlrange=\""
        << Num(ul[a]) << " " << Num(uu[a]) << "\"/>\n";
    }
    x << " </actuator>\n";
  }
  x << "</mujoco>\n";
  return x.str();
}

mjModel* LoadMjcf(const std::string& xml) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* file = "footfall.xml";
  if (mj_makeEmptyFileVFS(&vfs, file, static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(&vfs);
    throw std::runtime_error("referee: MuJoCo's virtual file system is full");
  }
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, file)], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(file, &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (m == nullptr) throw std::runtime_error(std::string("referee: MuJoCo rejected the MJCF: ") + error);
  return m;
}

MujocoTwin::MujocoTwin(const cito::ContactModel& model, const cito::CitoSpec& spec, const MjcfOptions& options) {
  edge_radius_ = Radius(model, spec, options);
  xml_ = BuildMjcf(model, spec, options);
  m_ = LoadMjcf(xml_);
  d_ = mj_makeData(m_);
  const std::vector<std::string> names = model.coordinate_names();
  for (const std::string& n : names) {
    const int j = mj_name2id(m_, mjOBJ_JOINT, n.c_str());
    if (j < 0) throw std::runtime_error("referee: MuJoCo model lacks joint '" + n + "'");
    qpos_index_.push_back(m_->jnt_qposadr[j]);
    dof_index_.push_back(m_->jnt_dofadr[j]);
    is_angle_.push_back(m_->jnt_type[j] == mjJNT_HINGE);
  }
  for (int c = 0; c < model.num_contacts(); ++c) {
    const std::string n = "contact" + std::to_string(c);
    contact_geom_.push_back(mj_name2id(m_, mjOBJ_GEOM, n.c_str()));
    const int spin = mj_name2id(m_, mjOBJ_JOINT, ("foot" + std::to_string(c) + "_spin").c_str());
    if (spin < 0) continue;
    std::vector<int> above;
    for (int b = m_->body_parentid[m_->jnt_bodyid[spin]]; b > 0; b = m_->body_parentid[b])
      for (int j = m_->body_jntadr[b]; j >= 0 && j < m_->body_jntadr[b] + m_->body_jntnum[b]; ++j)
        if (m_->jnt_type[j] == mjJNT_HINGE) above.push_back(m_->jnt_dofadr[j]);
    spins_.emplace_back(m_->jnt_dofadr[spin], above);
  }
}

MujocoTwin::~MujocoTwin() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

void MujocoTwin::SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  for (size_t i = 0; i < qpos_index_.size(); ++i) {
    d_->qpos[qpos_index_[i]] = q[i];
    d_->qvel[dof_index_[i]] = v[i];
  }
  for (const auto& [spin, above] : spins_) {  // every hinge turns about the same y axis
    double rate = 0.0;
    for (int dof : above) rate += d_->qvel[dof];
    d_->qvel[spin] = -rate;
  }
}

Eigen::VectorXd MujocoTwin::q() const {
  Eigen::VectorXd out(qpos_index_.size());
  for (size_t i = 0; i < qpos_index_.size(); ++i) out[i] = d_->qpos[qpos_index_[i]];
  return out;
}

Eigen::VectorXd MujocoTwin::v() const {
  Eigen::VectorXd out(dof_index_.size());
  for (size_t i = 0; i < dof_index_.size(); ++i) out[i] = d_->qvel[dof_index_[i]];
  return out;
}

bool MujocoTwin::InContact(int c, double max_distance) const {
  const int g = contact_geom_.at(c);
  for (int i = 0; i < d_->ncon; ++i)
    if ((d_->contact[i].geom1 == g || d_->contact[i].geom2 == g) && d_->contact[i].dist <= max_distance) return true;
  return false;
}

double MujocoTwin::MinContactDistance() const {
  double out = std::numeric_limits<double>::infinity();
  for (int i = 0; i < d_->ncon; ++i) out = std::min(out, static_cast<double>(d_->contact[i].dist));
  return out;
}

}  // namespace footfall::referee
