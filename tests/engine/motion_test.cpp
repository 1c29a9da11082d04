#include "core/error.hpp"
#include "engine/motion.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>
#include <fstream>

using namespace slosh::engine;

namespace {

constexpr double kPi = 3.14159265358979323846;

MotionSpec spec(const std::string& kind) {
  MotionSpec s;
  s.kind = kind;
  s.where = "test";
  return s;
}

// A material point's world position over time, and its velocity and acceleration by central
// differences; the analytic derivatives must match to the differences' O(h^2) truncation.
void check_derivatives(const Motion& m, double t, const Eigen::Vector3d& body) {
  constexpr double h = 1e-4;  // s
  // The differences' errors for the fastest motion below (the surge, A w^3 = 27 m/s^3, A w^4 =
  // 380 m/s^4): velocity h^2/6 |x'''| = 4.5e-8 m/s, acceleration h^2/12 |x''''| = 3.2e-7 m/s^2,
  // with round-off 4 eps |x| / h^2 ~ 1e-7 m/s^2 a metre. Measured: 4.7e-8 and 3.2e-7. The bounds are
  // four to six times that; a missing term is far above (without the Coriolis term 2 R' t', the
  // surge carried by the roll below missed by 9e-3 m/s^2, 2,000 times its bound: checked).
  constexpr double kVelocityTolerance = 2e-7;      // m/s, relative to 1 + |v|
  constexpr double kAccelerationTolerance = 2e-6;  // m/s^2, relative to 1 + |a|
  const RigidState s0 = m.state(t), sm = m.state(t - h), sp = m.state(t + h);
  const Eigen::Vector3d x = s0.to_world(body), xm = sm.to_world(body), xp = sp.to_world(body);
  const Eigen::Vector3d v_fd = (xp - xm) / (2 * h), a_fd = (xp - 2 * x + xm) / (h * h);
  INFO(m.describe() << " at t = " << t);
  CHECK((s0.velocity(x) - v_fd).norm() <= kVelocityTolerance * (1.0 + v_fd.norm()));
  CHECK((s0.acceleration(x) - a_fd).norm() <= kAccelerationTolerance * (1.0 + a_fd.norm()));
  // R stays a rotation.
  CHECK((s0.R * s0.R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
}

}  // namespace

TEST_CASE("every motion kind's velocity and acceleration agree with finite differences of its pose", "[motion]") {
  const Eigen::Vector3d body(0.3, -0.2, 0.15);
  std::vector<MotionSpec> specs;
  MotionSpec surge = spec("sinusoidal_translation");
  surge.axis = Eigen::Vector3d(1, 0.5, 0);
  surge.amplitude = 0.01;
  surge.period = 0.45;
  surge.phase_deg = 30;
  specs.push_back(surge);
  MotionSpec roll = spec("sinusoidal_rotation");
  roll.axis = Eigen::Vector3d(0, 1, 0.2);
  roll.centre = Eigen::Vector3d(0.25, 0, 0.1);
  roll.amplitude = 5;
  roll.period = 1.1;
  roll.ramp = 0.8;
  specs.push_back(roll);
  MotionSpec cv = spec("constant_velocity");
  cv.axis = Eigen::Vector3d(0, 0, 1);
  cv.speed = 0.3;
  cv.ramp = 0.5;
  specs.push_back(cv);
  MotionSpec cr = spec("constant_rotation");
  cr.axis = Eigen::Vector3d(0, 0, 1);
  cr.speed = 90;
  cr.start = 0.2;
  specs.push_back(cr);
  MotionSpec ca = spec("constant_acceleration");
  ca.axis = Eigen::Vector3d(1, 0, 0);
  ca.acceleration = 2.0;
  ca.ramp = 1.0;
  specs.push_back(ca);
  for (const auto& s : specs) {
    const auto m = make_motion(s);
    for (double t : {0.13, 0.41, 0.77, 1.9}) check_derivatives(*m, t, body);
  }
  // A chain: roll about one centre while surging.
  const auto chain = make_motion_chain({roll, surge});
  for (double t : {0.13, 0.41, 0.77, 1.9}) check_derivatives(*chain, t, body);
  // The other order: a surge in the body frame, carried by the roll, moves in a turning frame, so
  // its acceleration holds the Coriolis term 2 R' t' (the order above has R' = 0 in the outer motion).
  const auto carried = make_motion_chain({surge, roll});
  for (double t : {0.13, 0.41, 0.77, 1.9}) check_derivatives(*carried, t, body);
}

TEST_CASE("a ramp starts a motion from rest and reaches it in full after the ramp", "[motion]") {
  MotionSpec s = spec("sinusoidal_translation");
  s.amplitude = 0.02;
  s.period = 0.5;
  s.ramp = 1.0;
  const auto m = make_motion(s);
  const RigidState at0 = m->state(0.0), early = m->state(1e-3);
  CHECK(at0.t.norm() == 0.0);
  CHECK(early.dt.norm() < 1e-6);   // velocity grows as t^3 from rest
  CHECK(early.ddt.norm() < 1e-3);  // acceleration as t^2: no jump at the start
  const double t = 1.3;
  CHECK(m->state(t).t.x() == Approx(0.02 * std::sin(2 * kPi * t / 0.5)).epsilon(1e-12));
}

TEST_CASE("composition applies the first motion to the body first", "[motion]") {
  // A quarter turn about z through the origin, then a translation by +1 m in x: the body point
  // (1, 0, 0) goes to (0, 1, 0) and then to (1, 1, 0); the other order would give (0, 2, 0).
  MotionSpec turn = spec("constant_rotation");
  turn.axis = Eigen::Vector3d::UnitZ();
  turn.speed = 90;  // deg/s, so 90 degrees at t = 1 s
  MotionSpec shift = spec("constant_velocity");
  shift.axis = Eigen::Vector3d::UnitX();
  shift.speed = 1.0;
  const RigidState s = make_motion_chain({turn, shift})->state(1.0);
  CHECK((s.to_world(Eigen::Vector3d(1, 0, 0)) - Eigen::Vector3d(1, 1, 0)).norm() < 1e-12);
  CHECK((s.to_body(s.to_world(Eigen::Vector3d(0.2, 0.3, 0.4))) - Eigen::Vector3d(0.2, 0.3, 0.4)).norm() < 1e-12);
  CHECK((s.angular_velocity() - Eigen::Vector3d(0, 0, kPi / 2)).norm() < 1e-12);
}

TEST_CASE("a tabulated 6-DOF record reproduces the analytic motion it samples", "[motion]") {
  // A roll of 4 degrees and a surge of 1 cm, both at T = 1 s, about the centre (0.2, 0, 0.1),
  // tabulated every 5 ms in Euler angles and again in quaternions.
  const double T = 1.0, A = 0.01, R = 4.0;
  const Eigen::Vector3d centre(0.2, 0.0, 0.1);
  std::string angles = "# time x y z roll pitch yaw\n", quats = "# time x y z qw qx qy qz\n";
  for (int k = 0; k <= 600; ++k) {
    const double t = 0.005 * k;
    const double x = A * std::sin(2 * kPi * t / T), roll = R * std::sin(2 * kPi * t / T);
    angles += fmt::format("{:.6f} {:.12g} 0 0 {:.12g} 0 0\n", t, x, roll);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(roll * kPi / 180, Eigen::Vector3d::UnitX()));
    quats += fmt::format("{:.6f},{:.12g},0,0,{:.15g},{:.15g},{:.15g},{:.15g}\n", t, x, q.w(), q.x(), q.y(), q.z());
  }
  MotionSpec roll = spec("sinusoidal_rotation");
  roll.axis = Eigen::Vector3d::UnitX();
  roll.centre = centre;
  roll.amplitude = R;
  roll.period = T;
  MotionSpec surge = spec("sinusoidal_translation");
  surge.axis = Eigen::Vector3d::UnitX();
  surge.amplitude = A;
  surge.period = T;
  const auto exact = make_motion_chain({roll, surge});
  for (const std::string& text : {angles, quats}) {
    MotionSpec tab = spec("tabulated");
    tab.file = slosh::test::write_temp("motion.csv", text);
    tab.centre = centre;
    const auto m = make_motion(tab);
    const Eigen::Vector3d body(0.5, 0.1, 0.3);
    // The first and last rows too: a record that starts in motion gives its velocity there (the
    // natural spline's zero curvature at its ends matches a sine's at 0 and 3 s).
    for (double t : {0.0, 0.5012, 1.2345, 2.2, 3.0}) {
      const RigidState a = m->state(t), b = exact->state(t);
      const Eigen::Vector3d x = b.to_world(body);
      INFO("t = " << t);
      // A cubic spline at 5 ms spacing: position error ~ h^4 |x''''| / 384, velocity ~ h^3, acceleration ~ h^2.
      CHECK((a.to_world(body) - x).norm() < 1e-8);
      CHECK((a.velocity(x) - b.velocity(x)).norm() < 1e-5);
      CHECK((a.acceleration(x) - b.acceleration(x)).norm() < 2e-3);
    }
  }
}

TEST_CASE("the 6-DOF file parser names the line of a malformed row", "[motion][bad-input]") {
  auto message = [](const std::string& text) {
    MotionSpec tab = spec("tabulated");
    tab.file = slosh::test::write_temp("bad-motion.csv", text);
    try {
      make_motion(tab);
    } catch (const slosh::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string ok = "0 0 0 0 0 0 0\n0.1 0 0 0 0 0 0\n";
  CHECK_THAT(message(ok + "0.05 0 0 0 0 0 0\n"), Catch::Contains(":3:") && Catch::Contains("does not increase"));
  CHECK_THAT(message(ok + "0.2 0 0 0 0 0\n"), Catch::Contains(":3:") && Catch::Contains("6 columns"));
  CHECK_THAT(message("# header\n0 0 0 0 0 0 0\n0.1 0 nan 0 0 0 0\n"), Catch::Contains(":3:") && Catch::Contains("not finite"));
  CHECK_THAT(message(ok + "0.2 0 0 0 abc 0 0\n"), Catch::Contains(":3:") && Catch::Contains("not a number"));
  CHECK_THAT(message("0 0 0 0 2 0 0 0\n"), Catch::Contains("unit quaternion"));
  CHECK_THAT(message("0 0 0 0 0 0 0\n"), Catch::Contains("at least two rows"));
  CHECK_THAT(message(ok + "0.2 0 0 0 1 0 0 0\n"), Catch::Contains(":3:") && Catch::Contains("earlier rows have 7"));
  // A spreadsheet's header row gets a hint; one later in the file is a bad value like any other.
  CHECK_THAT(message("time,x,y,z,roll,pitch,yaw\n" + ok), Catch::Contains(":1: 'time' is not a number; a header row must start with '#'"));
  CHECK_THAT(message(ok + "0.2 0 0 0 abc 0 0\n"), !Catch::Contains("header row"));
  // A UTF-8 byte-order mark before the first value is skipped.
  CHECK_THAT(message("\xEF\xBB\xBF" + ok), Catch::Equals("no error"));
  MotionSpec missing = spec("tabulated");
  missing.file = "/nonexistent/motion.csv";
  CHECK_THROWS_AS(make_motion(missing), slosh::InputError);
}

TEST_CASE("nonsense motion parameters are refused with the item named", "[motion][bad-input]") {
  MotionSpec s = spec("sinusoidal_translation");
  s.where = "scene.toml:12";
  s.period = 0.0;
  CHECK_THROWS_WITH(make_motion(s), Catch::Contains("scene.toml:12") && Catch::Contains("period"));
  s.period = 1.0;
  s.axis = Eigen::Vector3d::Zero();
  CHECK_THROWS_WITH(make_motion(s), Catch::Contains("axis"));
  MotionSpec u = spec("wobble");
  CHECK_THROWS_WITH(make_motion(u), Catch::Contains("unknown motion kind"));
}

TEST_CASE("a ramped constant acceleration rises monotonically to its value, without overshoot", "[motion]") {
  MotionSpec s = spec("constant_acceleration");
  s.axis = Eigen::Vector3d::UnitX();
  s.acceleration = 2.0;
  s.ramp = 3.0;
  const auto m = make_motion(s);
  double last = 0;
  for (double t = 0.05; t < 5.0; t += 0.05) {
    const double a = m->state(t).ddt.x();
    CHECK(a >= last - 1e-12);
    CHECK(a <= 2.0 + 1e-12);
    last = a;
  }
  CHECK(m->state(4.0).ddt.x() == Approx(2.0));
  // Velocity after the ramp: the integral of a s(t/ramp) is a (t - ramp/2).
  CHECK(m->state(4.0).dt.x() == Approx(2.0 * (4.0 - 1.5)).epsilon(1e-12));
}
