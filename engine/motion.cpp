#include "engine/motion.hpp"

#include "core/error.hpp"
#include "engine/options.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace slosh::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d k;
  k << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return k;
}

// A scalar coordinate q(tau) with its first two derivatives.
struct Coordinate {
  double q = 0, dq = 0, ddq = 0;
};

// Multiplies a coordinate by the ramp s(tau / ramp): starts any motion from rest, C2 in time.
Coordinate ramped(Coordinate c, double tau, double ramp) {
  if (ramp <= 0.0) return c;
  double s, ds, dds;
  smoothstep5(tau / ramp, s, ds, dds);
  ds /= ramp;
  dds /= ramp * ramp;
  return {s * c.q, ds * c.q + s * c.dq, dds * c.q + 2.0 * ds * c.dq + s * c.ddq};
}

// The integrals of the ramp: S1(u) = int_0^u s, S2(u) = int_0^u S1 (u in units of the ramp time).
double ramp_integral1(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 0.5 + (u - 1.0);
  return u * u * u * u * (2.5 - 3.0 * u + u * u);
}
double ramp_integral2(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0 / 7.0 + 0.5 * (u - 1.0) + 0.5 * (u - 1.0) * (u - 1.0);
  return u * u * u * u * u * (0.5 - 0.5 * u + u * u / 7.0);
}

// A constant rate (velocity, angular velocity or acceleration) switched on through the ramp: the
// rate itself is multiplied by s(tau / ramp), so the motion starts from rest and never overshoots.
// order 1: q' = c s; order 2: q'' = c s.
Coordinate ramped_rate(double c, int order, double tau, double ramp) {
  if (ramp <= 0.0) return order == 1 ? Coordinate{c * tau, c, 0.0} : Coordinate{0.5 * c * tau * tau, c * tau, c};
  const double u = tau / ramp;
  double s, ds, dds;
  smoothstep5(u, s, ds, dds);
  if (order == 1) return {c * ramp * ramp_integral1(u), c * s, c * ds / ramp};
  return {c * ramp * ramp * ramp_integral2(u), c * ramp * ramp_integral1(u), c * s};
}

class AnalyticMotion final : public Motion {
 public:
  explicit AnalyticMotion(MotionSpec spec) : s_(std::move(spec)) {}
  RigidState state(double time) const override {
    const double tau = time - s_.start;
    if (tau < 0.0) return {};  // at rest before the start; at the start itself the right-hand limit (an impulsive start has its velocity)
    Coordinate c;
    if (s_.kind == "sinusoidal_translation" || s_.kind == "sinusoidal_rotation") {
      // The ramp multiplies the displacement (or angle).
      const double w = 2.0 * std::numbers::pi / s_.period, phase = s_.phase_deg * kDeg;
      const double a = s_.kind == "sinusoidal_rotation" ? s_.amplitude * kDeg : s_.amplitude;
      c = ramped({a * std::sin(w * tau + phase), a * w * std::cos(w * tau + phase), -a * w * w * std::sin(w * tau + phase)}, tau, s_.ramp);
    } else if (s_.kind == "constant_velocity") {
      c = ramped_rate(s_.speed, 1, tau, s_.ramp);
    } else if (s_.kind == "constant_rotation") {
      c = ramped_rate(s_.speed * kDeg, 1, tau, s_.ramp);
    } else {
      c = ramped_rate(s_.acceleration, 2, tau, s_.ramp);
    }
    const bool rotation = s_.kind == "sinusoidal_rotation" || s_.kind == "constant_rotation";
    return rotation ? rotation_about(s_.axis, s_.centre, c.q, c.dq, c.ddq) : translation_along(s_.axis, c.q, c.dq, c.ddq);
  }
  std::string describe() const override { return s_.kind; }

 private:
  MotionSpec s_;
};

// Natural cubic spline through (x_i, y_i): C2, so the derived acceleration is continuous.
class Spline {
 public:
  Spline() = default;
  Spline(const std::vector<double>& x, const std::vector<double>& y) : x_(x), y_(y), m_(x.size(), 0.0) {
    const std::size_t n = x.size();
    if (n < 3) return;
    // Tridiagonal system for the second derivatives, m_0 = m_{n-1} = 0 (Thomas algorithm).
    std::vector<double> c(n, 0.0), d(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
      const double a = h0 / 6.0, b = (h0 + h1) / 3.0, cc = h1 / 6.0;
      const double r = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0;
      const double denom = b - a * c[i - 1];
      c[i] = cc / denom;
      d[i] = (r - a * d[i - 1]) / denom;
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
      m_[i] = d[i] - c[i] * m_[i + 1];
      if (i == 1) break;
    }
  }
  // Value and derivatives at t; outside the table the end value holds, at rest.
  Coordinate at(double t) const {
    // Held before the first row and after the last; at the rows themselves the spline's own
    // one-sided value, so that a record that starts in motion starts the fluid with its velocity
    // (the held value, at rest, started it from rest: an impulse at the first step).
    if (t < x_.front()) return {y_.front(), 0.0, 0.0};
    if (t > x_.back()) return {y_.back(), 0.0, 0.0};
    const std::size_t i = std::min(static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), t) - x_.begin()) - 1, x_.size() - 2);
    const double h = x_[i + 1] - x_[i], a = (x_[i + 1] - t) / h, b = (t - x_[i]) / h;
    const double q = a * y_[i] + b * y_[i + 1] + ((a * a * a - a) * m_[i] + (b * b * b - b) * m_[i + 1]) * h * h / 6.0;
    const double dq = (y_[i + 1] - y_[i]) / h + (-(3.0 * a * a - 1.0) * m_[i] + (3.0 * b * b - 1.0) * m_[i + 1]) * h / 6.0;
    const double ddq = a * m_[i] + b * m_[i + 1];
    return {q, dq, ddq};
  }

 private:
  std::vector<double> x_, y_, m_;
};

class TabulatedMotion final : public Motion {
 public:
  TabulatedMotion(const MotionTable& table, MotionSpec spec) : s_(std::move(spec)) {
    for (int k = 0; k < 3; ++k) {
      std::vector<double> p, a;
      for (std::size_t i = 0; i < table.time.size(); ++i) {
        p.push_back(table.position[i][k]);
        a.push_back(table.angles[i][k]);
      }
      position_[k] = Spline(table.time, p);
      angle_[k] = Spline(table.time, a);
    }
  }
  RigidState state(double time) const override {
    const double tau = time - s_.start;
    // R = Rz(yaw) Ry(pitch) Rx(roll) about the centre, then the centre's displacement.
    RigidState r;
    const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
    for (int k = 0; k < 3; ++k) {
      const Coordinate c = ramped(angle_[k].at(tau), tau, s_.ramp);
      r = compose(rotation_about(axes[k], s_.centre, c.q, c.dq, c.ddq), r);
    }
    for (int k = 0; k < 3; ++k) {
      const Coordinate c = ramped(position_[k].at(tau), tau, s_.ramp);
      r = compose(translation_along(axes[k], c.q, c.dq, c.ddq), r);
    }
    return r;
  }
  std::string describe() const override { return "tabulated " + s_.file; }

 private:
  MotionSpec s_;
  Spline position_[3], angle_[3];
};

class MotionChain final : public Motion {
 public:
  explicit MotionChain(std::vector<std::unique_ptr<Motion>> parts) : parts_(std::move(parts)) {}
  RigidState state(double time) const override {
    RigidState r;
    for (const auto& m : parts_) r = compose(m->state(time), r);
    return r;
  }
  std::string describe() const override {
    std::string s;
    for (const auto& m : parts_) s += (s.empty() ? "" : " then ") + m->describe();
    return s.empty() ? "at rest" : s;
  }

 private:
  std::vector<std::unique_ptr<Motion>> parts_;
};

[[noreturn]] void bad(const MotionSpec& s, const std::string& what) {
  throw InputError(fmt::format("{}: motion '{}': {}", s.where, s.kind, what));
}

}  // namespace

Eigen::Vector3d RigidState::angular_velocity() const {
  const Eigen::Matrix3d w = dR * R.transpose();
  return {0.5 * (w(2, 1) - w(1, 2)), 0.5 * (w(0, 2) - w(2, 0)), 0.5 * (w(1, 0) - w(0, 1))};
}

bool RigidState::is_identity() const {
  return R == Eigen::Matrix3d::Identity() && t.isZero(0.0) && dR.isZero(0.0) && ddR.isZero(0.0) && dt.isZero(0.0) && ddt.isZero(0.0);
}

RigidState compose(const RigidState& o, const RigidState& i) {
  RigidState r;
  r.R = o.R * i.R;
  r.dR = o.dR * i.R + o.R * i.dR;
  r.ddR = o.ddR * i.R + 2.0 * o.dR * i.dR + o.R * i.ddR;
  r.t = o.R * i.t + o.t;
  r.dt = o.dR * i.t + o.R * i.dt + o.dt;
  r.ddt = o.ddR * i.t + 2.0 * o.dR * i.dt + o.R * i.ddt + o.ddt;
  return r;
}

RigidState rotation_about(const Eigen::Vector3d& axis, const Eigen::Vector3d& centre, double q, double dq, double ddq) {
  // R = exp(q K); R' = q' K R; R'' = (q'' K + q'^2 K^2) R; x -> c + R (x - c), so t = c - R c.
  const Eigen::Matrix3d K = skew(axis.normalized());
  RigidState r;
  r.R = Eigen::AngleAxisd(q, axis.normalized()).toRotationMatrix();
  r.dR = dq * K * r.R;
  r.ddR = (ddq * K + dq * dq * K * K) * r.R;
  r.t = centre - r.R * centre;
  r.dt = -r.dR * centre;
  r.ddt = -r.ddR * centre;
  return r;
}

RigidState translation_along(const Eigen::Vector3d& direction, double q, double dq, double ddq) {
  const Eigen::Vector3d e = direction.normalized();
  RigidState r;
  r.t = q * e;
  r.dt = dq * e;
  r.ddt = ddq * e;
  return r;
}

void smoothstep5(double u, double& s, double& ds, double& dds) {
  if (u <= 0.0) { s = ds = dds = 0.0; return; }
  if (u >= 1.0) { s = 1.0; ds = dds = 0.0; return; }
  s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  ds = 30.0 * u * u * (1.0 - u) * (1.0 - u);
  dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
}

MotionTable read_motion_table(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw InputError(fmt::format("{}: is {}, not a motion file (a CSV of time and motion)", path,
                                 std::filesystem::is_directory(path, ec) ? "a folder" : "not a regular file (a device or a pipe)"));
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the motion file (check the path; it is resolved against the scene's folder)", path));
  MotionTable table;
  std::string line;
  int line_no = 0;
  std::size_t columns = 0;
  while (std::getline(in, line)) {
    ++line_no;
    // A UTF-8 byte-order mark (spreadsheet exports write one) is no part of the first value.
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    std::istringstream row(line);
    std::vector<double> v;
    std::string word;
    while (row >> word) {
      char* end = nullptr;
      const double x = std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end != '\0')
        throw InputError(fmt::format("{}:{}: '{}' is not a number{}", path, line_no, word,
                                     table.time.empty() && std::isalpha(static_cast<unsigned char>(word[0]))
                                         ? "; a header row must start with '#' (a comment), as every line of text does"
                                         : ""));
      if (!std::isfinite(x)) throw InputError(fmt::format("{}:{}: '{}' is not finite (NaN or infinity)", path, line_no, word));
      v.push_back(x);
    }
    if (v.size() != 7 && v.size() != 8)
      throw InputError(fmt::format("{}:{}: {} columns; a row is 'time x y z roll pitch yaw' (7) or 'time x y z qw qx qy qz' (8)",
                                   path, line_no, v.size()));
    if (columns != 0 && v.size() != columns)
      throw InputError(fmt::format("{}:{}: {} columns, but earlier rows have {}", path, line_no, v.size(), columns));
    columns = v.size();
    if (!table.time.empty() && !(v[0] > table.time.back()))
      throw InputError(fmt::format("{}:{}: time {} s does not increase (previous row: {} s)", path, line_no, v[0], table.time.back()));
    Eigen::Vector3d angles;
    if (columns == 7) {
      angles = Eigen::Vector3d(v[4], v[5], v[6]) * kDeg;
    } else {
      Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
      const double norm = q.norm();
      if (std::abs(norm - 1.0) > 1e-3)
        throw InputError(fmt::format("{}:{}: the quaternion has norm {:.6g}; it must be a unit quaternion (w x y z)", path, line_no, norm));
      const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
      // Z-Y-X angles of R = Rz(yaw) Ry(pitch) Rx(roll).
      angles = Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0)));
      if (!table.angles.empty())  // unwrap: keep each angle within pi of the previous row's
        for (int k = 0; k < 3; ++k)
          angles[k] += 2.0 * std::numbers::pi * std::round((table.angles.back()[k] - angles[k]) / (2.0 * std::numbers::pi));
    }
    table.time.push_back(v[0]);
    table.position.emplace_back(v[1], v[2], v[3]);
    table.angles.push_back(angles);
  }
  if (table.time.size() < 2) throw InputError(fmt::format("{}: needs at least two rows of motion (has {})", path, table.time.size()));
  return table;
}

std::unique_ptr<Motion> make_motion(const MotionSpec& s) {
  static const std::vector<std::string> kinds = {"sinusoidal_translation", "sinusoidal_rotation", "constant_velocity",
                                                 "constant_rotation", "constant_acceleration", "tabulated"};
  if (std::find(kinds.begin(), kinds.end(), s.kind) == kinds.end()) {
    std::string list;
    for (const auto& k : kinds) list += (list.empty() ? "" : ", ") + k;
    throw InputError(fmt::format("{}: unknown motion kind '{}'; known kinds: {}", s.where, s.kind, list));
  }
  auto finite = [](double x) { return std::isfinite(x); };
  if (!(s.axis.allFinite() && s.axis.norm() > 0.0)) bad(s, "axis must be a non-zero vector");
  if (!s.centre.allFinite()) bad(s, "centre must be finite");
  if (!(finite(s.ramp) && s.ramp >= 0.0)) bad(s, "ramp must be >= 0 s");
  // The ramp's derivatives divide by ramp^2: at 1e-300 s that underflowed to 0 and the tank's
  // acceleration came out NaN (the run stopped at step 1). Below kShortestStep, the least dt_max or
  // output interval a scene may write, a ramp is a jump in any case. (A ramp shorter than the run's steps, which
  // are far longer, is accepted and acts as a jump too.)
  if (s.ramp > 0.0 && s.ramp < kShortestStep)
    bad(s, fmt::format("ramp = {:.3g} s is below {} s, the least step cap (dt_max, an output interval) a scene may write: a ramp that short is a jump; give 0 "
                       "(no ramp) or a ramp of several time steps (a ramp of a forcing period is usual)",
                       s.ramp, kShortestStep));
  if (!(finite(s.start) && s.start >= 0.0)) bad(s, "start must be >= 0 s");
  if (s.kind.rfind("sinusoidal", 0) == 0) {
    if (!(finite(s.period) && s.period > 0.0)) bad(s, "period must be > 0 s");
    if (!finite(s.amplitude) || !finite(s.phase_deg)) bad(s, "amplitude and phase_deg must be finite");
    // Starting late without a ramp, a sinusoid whose phase is not 0 or 180 degrees puts the wall at
    // A sin(phase) at once: a jump of position that no time step can follow.
    constexpr double kJumpFraction = 1e-9;  // of the amplitude: sin(phase) at 0 or 180 degrees, to round-off
    if (s.start > 0.0 && s.ramp == 0.0 && std::abs(std::sin(s.phase_deg * kDeg)) > kJumpFraction)
      bad(s, fmt::format("starting at {} s with phase_deg = {} and no ramp, the wall would jump by {:.3g} of the amplitude at once: "
                         "give a ramp, or a phase of 0 or 180 degrees",
                         s.start, s.phase_deg, std::abs(std::sin(s.phase_deg * kDeg))));
  }
  if ((s.kind == "constant_velocity" || s.kind == "constant_rotation") && !finite(s.speed)) bad(s, "speed must be finite");
  if (s.kind == "constant_acceleration" && !finite(s.acceleration)) bad(s, "acceleration must be finite");
  if (s.kind == "tabulated") return std::make_unique<TabulatedMotion>(read_motion_table(s.file), s);
  return std::make_unique<AnalyticMotion>(s);
}

std::unique_ptr<Motion> make_motion_chain(const std::vector<MotionSpec>& specs) {
  std::vector<std::unique_ptr<Motion>> parts;
  for (const auto& s : specs) parts.push_back(make_motion(s));
  return std::make_unique<MotionChain>(std::move(parts));
}

}  // namespace slosh::engine
