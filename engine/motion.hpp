#pragma once
// Prescribed rigid-body motion: a wall's pose, velocity and acceleration as functions of time.
//
// A pose maps the body frame (the wall as the scene gives it, at rest) to the world:
//   x_world = R(t) x_body + t(t).
// A RigidState carries R, t and their first and second time derivatives, so that the velocity and
// acceleration of any material point follow without finite differences:
//   v(x) = W (x - t) + t',  W = R' R^T  (skew: the angular velocity),
//   a(x) = A (x - t) + t'', A = R'' R^T.
// Motions compose (the first listed acts first on the body): translation plus rotation at once, a
// roll about one centre plus a surge, a tabulated 6-DOF record. Everything is 3D; a 2D scene uses
// the xy plane (rotations about z).
#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

namespace slosh::engine {

struct RigidState {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity(), dR = Eigen::Matrix3d::Zero(), ddR = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), dt = Eigen::Vector3d::Zero(), ddt = Eigen::Vector3d::Zero();  // m, m/s, m/s^2

  Eigen::Vector3d to_world(const Eigen::Vector3d& body) const { return R * body + t; }
  Eigen::Vector3d to_body(const Eigen::Vector3d& world) const { return R.transpose() * (world - t); }
  Eigen::Vector3d velocity(const Eigen::Vector3d& world) const { return dR * R.transpose() * (world - t) + dt; }       // m/s
  Eigen::Vector3d acceleration(const Eigen::Vector3d& world) const { return ddR * R.transpose() * (world - t) + ddt; }  // m/s^2
  // Angular velocity (rad/s, world frame), the axial vector of W = R' R^T.
  Eigen::Vector3d angular_velocity() const;
  bool is_identity() const;
};

// outer after inner: x -> outer(inner(x)), with the derivatives by the product rule.
RigidState compose(const RigidState& outer, const RigidState& inner);

// A rotation by angle q(t) (rad) about a fixed unit axis through centre c (m), given q, q', q''.
RigidState rotation_about(const Eigen::Vector3d& axis, const Eigen::Vector3d& centre, double q, double dq, double ddq);
// A translation by q(t) (m) along a fixed unit direction, given q, q', q''.
RigidState translation_along(const Eigen::Vector3d& direction, double q, double dq, double ddq);

// One motion kind. state(t) must be smooth enough that velocity and acceleration carry no spikes.
class Motion {
 public:
  virtual ~Motion() = default;
  virtual RigidState state(double time) const = 0;
  virtual std::string describe() const = 0;
};

// The scene's description of one motion kind (README.md, "Motion"). Units: m, s, degrees.
struct MotionSpec {
  std::string kind;  // sinusoidal_translation, sinusoidal_rotation, constant_velocity,
                     // constant_rotation, constant_acceleration, tabulated
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // direction of translation, or rotation axis (normalised)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // m, rotation centre (rotations, tabulated)
  double amplitude = 0.0;   // m (translation) or degrees (rotation)
  double period = 0.0;      // s
  double phase_deg = 0.0;   // degrees: q = A sin(2 pi t / T + phase)
  double speed = 0.0;       // m/s (constant_velocity) or degrees/s (constant_rotation)
  double acceleration = 0.0;  // m/s^2 (constant_acceleration)
  // s, smooth ramp-in from rest with the C2 quintic smoothstep s(t/ramp): it multiplies a
  // sinusoid's displacement (or angle), a constant velocity's speed, a constant acceleration itself.
  double ramp = 0.0;
  double start = 0.0;       // s, the motion starts here (at rest before)
  std::string file;         // tabulated: path of the 6-DOF file
  std::string where;        // "file:line" for messages
  std::string period_where;  // "file:line" of the period key (the step cap's refusal names it); empty: where
};

// Builds one motion; throws InputError naming spec.where on nonsense parameters or a bad file.
std::unique_ptr<Motion> make_motion(const MotionSpec& spec);
// A chain of motions, the first applied first to the body. An empty chain is at rest.
std::unique_ptr<Motion> make_motion_chain(const std::vector<MotionSpec>& specs);

// The C2 ramp s(u) = u^3 (10 - 15 u + 6 u^2) on [0, 1] (0 below, 1 above) and its derivatives.
void smoothstep5(double u, double& s, double& ds, double& dds);

// A tabulated 6-DOF record (README.md, "Tabulated motion"): rows "time x y z roll pitch yaw"
// (s, m, degrees; R = Rz(yaw) Ry(pitch) Rx(roll) about the scene's centre) or
// "time x y z qw qx qy qz" (a unit quaternion). Lines starting with '#' and blank lines are skipped.
// Throws InputError naming file:line for a wrong column count, a non-number, NaN, a time that does
// not increase, or fewer than two rows.
struct MotionTable {
  std::vector<double> time;                    // s
  std::vector<Eigen::Vector3d> position;       // m
  std::vector<Eigen::Vector3d> angles;         // rad (roll, pitch, yaw), unwrapped
};
MotionTable read_motion_table(const std::string& path);

}  // namespace slosh::engine
