// toml11 stays behind this file (STYLE.md, point 10).
#include "scene/scene.hpp"

#include "core/error.hpp"
#include "engine/walls.hpp"

#include <toml.hpp>

#include <cctype>
#include <filesystem>
#include <limits>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace slosh::scene {
namespace {

using Value = toml::value;

std::string where(const Value& v) {
  const toml::source_location loc = v.location();
  // A value given by --set is parsed from a one-line text named after it ("--set simulation.l0").
  if (loc.line() == 0 || loc.file_name().rfind("--set ", 0) == 0) return loc.file_name();
  return fmt::format("{}:{}", loc.file_name(), loc.line());
}

// Probe and wall names head probes.csv's columns (a force probe's NAME.fx, a moving wall's
// NAME.x) and name the plots' files (plot_probes.py groups columns by the text before the first
// dot): letters, digits, '_' and '-' keep every column and file name unambiguous.
bool is_plain_name(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

// Twice an outline's area below this fraction of its longest edge squared is none (collinear
// vertices, to round-off).
constexpr double kOutlineAreaRoundOff = 1e-12;

// Whether segments ab and cd share a point (touching counts), by the signs of cross products.
bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return (p - o).x() * (q - o).y() - (p - o).y() * (q - o).x();
  };
  auto within = [](const Eigen::Vector2d& o, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {  // q on line op: inside its box
    return std::min(o.x(), p.x()) <= q.x() && q.x() <= std::max(o.x(), p.x()) && std::min(o.y(), p.y()) <= q.y() && q.y() <= std::max(o.y(), p.y());
  };
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && within(c, d, a)) || (d2 == 0 && within(c, d, b)) || (d3 == 0 && within(a, b, c)) || (d4 == 0 && within(a, b, d));
}

// A polygon or prism outline must be a simple one: no repeated consecutive vertex, no two edges
// that are not neighbours meeting, and (closed) some area. A bow-tie tank ran with the pressure
// solve missing its tolerance; a degenerate one was refused with a message about its fill.
void check_outline(WallSpec& spec, bool closed) {
  // A closed outline written with its first vertex repeated at the end (a common way to write one)
  // is the same outline without the repeat.
  if (closed && spec.vertices.size() > 3 && spec.vertices.back() == spec.vertices.front()) spec.vertices.pop_back();
  const auto& v = spec.vertices;
  const std::size_t n = v.size(), edges = closed ? n : n - 1;
  for (std::size_t i = 0; i < edges; ++i)
    if (v[i] == v[(i + 1) % n])
      throw InputError(fmt::format("{}: wall '{}': vertices {} and {} are the same point; drop one", spec.where, spec.name, i, (i + 1) % n));
  for (std::size_t i = 0; i < edges; ++i)
    for (std::size_t j = i + 1; j < edges; ++j) {
      const bool neighbours = j == i + 1 || (closed && i == 0 && j == edges - 1);
      if (neighbours) continue;
      if (segments_meet(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]))
        throw InputError(fmt::format("{}: wall '{}': its outline crosses itself (the edge from vertex {} and the edge from vertex {} "
                                     "meet); a wall's outline must not cross or touch itself: list the vertices in order around it",
                                     spec.where, spec.name, i, j));
    }
  if (closed) {
    if (n < 3) throw InputError(fmt::format("{}: wall '{}': a closed outline needs at least 3 vertices", spec.where, spec.name));
    double area2 = 0.0, size = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& a = v[i];
      const Eigen::Vector2d& b = v[(i + 1) % n];
      area2 += a.x() * b.y() - a.y() * b.x();
      size = std::max(size, (b - a).norm());
    }
    if (!(std::abs(area2) > kOutlineAreaRoundOff * size * size))
      throw InputError(fmt::format("{}: wall '{}': its outline encloses no area (its vertices lie on one line)", spec.where, spec.name));
  }
}

// A scene's name is the default run folder's (runs/NAME): one path component, below runs/.
bool is_folder_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find_first_of(std::string("/\\\0", 3)) == std::string::npos;
}

const char* type_name(const Value& v) {
  switch (v.type()) {
    case toml::value_t::boolean: return "a boolean";
    case toml::value_t::integer: return "an integer";
    case toml::value_t::floating: return "a number";
    case toml::value_t::string: return "a string";
    case toml::value_t::array: return "an array";
    case toml::value_t::table: return "a table";
    default: return "a date or time";
  }
}

// Reads one table, remembers which keys were used, and rejects the rest.
class Reader {
 public:
  Reader(const Value& table, std::string section, std::string file) : t_(table), section_(std::move(section)), file_(std::move(file)) {
    if (!t_.is_table()) throw InputError(fmt::format("{}: [{}] must be a table", where(t_), section_));
  }
  bool has(const std::string& key) const {
    asked_.insert(key);
    return t_.as_table().count(key) > 0;
  }
  const Value& raw(const std::string& key) {
    used_.insert(key);
    asked_.insert(key);
    return t_.as_table().at(key);
  }
  std::string key_name(const std::string& key) const { return section_.empty() ? key : section_ + "." + key; }
  const std::string& section() const { return section_; }

  double number(const std::string& key, double fallback) { return has(key) ? number(key) : (used_.insert(key), fallback); }
  double number(const std::string& key) {
    const Value& v = require(key);
    if (v.is_floating()) return finite(key, v, v.as_floating());
    if (v.is_integer()) return static_cast<double>(v.as_integer());
    throw type(key, v, "a number");
  }
  // toml11 reads a literal beyond a double's range (1e400) as the largest double, 1.8e308, not as
  // an error: taken as an end time, that run never ended. Such a value, inf and nan are refused.
  double finite(const std::string& key, const Value& v, double x) const {
    if (!std::isfinite(x) || std::abs(x) >= std::numeric_limits<double>::max())
      throw InputError(fmt::format("{}: {} = {} is not a finite number within a double's range (about 1.8e308)", where(v), key_name(key),
                                   std::isnan(x) ? "nan" : std::abs(x) >= std::numeric_limits<double>::max() ? (x > 0 ? "1e308 or more" : "-1e308 or less") : "inf"));
    return x;
  }
  int integer(const std::string& key, int fallback) {
    if (!has(key)) return (used_.insert(key), fallback);
    const Value& v = require(key);
    if (!v.is_integer()) throw type(key, v, "an integer");
    const auto value = v.as_integer();
    if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
      throw InputError(fmt::format("{}: {} = {} is out of range (a whole number between {} and {})", where(v), key_name(key), value,
                                   std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
    return static_cast<int>(value);
  }
  bool boolean(const std::string& key, bool fallback) {
    if (!has(key)) return (used_.insert(key), fallback);
    const Value& v = require(key);
    if (!v.is_boolean()) throw type(key, v, "true or false");
    return v.as_boolean();
  }
  std::string string(const std::string& key, const std::string& fallback) { return has(key) ? string(key) : (used_.insert(key), fallback); }
  std::string string(const std::string& key) {
    const Value& v = require(key);
    if (!v.is_string()) throw type(key, v, "a string in quotes");
    return v.as_string().str;
  }
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed) {
    const std::string s = string(key, fallback);
    if (std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
      throw InputError(fmt::format("{}: {} = \"{}\" is not one of {}", has(key) ? where(t_.as_table().at(key)) : file_, key_name(key), s, list));
    }
    return s;
  }
  std::vector<double> numbers(const std::string& key, std::size_t count) {
    const Value& v = require(key);
    if (!v.is_array()) throw type(key, v, fmt::format("an array of {} numbers", count));
    std::vector<double> out;
    for (const Value& e : v.as_array()) {
      if (e.is_floating()) out.push_back(finite(key, e, e.as_floating()));
      else if (e.is_integer()) out.push_back(static_cast<double>(e.as_integer()));
      else throw type(key, e, "a number");
    }
    if (out.size() != count)
      throw InputError(fmt::format("{}: {} needs {} numbers ({}D scene), got {}", where(v), key_name(key), count, count, out.size()));
    for (double x : out)
      if (!std::isfinite(x)) throw InputError(fmt::format("{}: {} has a non-finite number", where(v), key_name(key)));
    return out;
  }
  const Value& require(const std::string& key) {
    if (!has(key)) {
      // A misspelt key (fill_level for fill_height) would only be named as unknown once the
      // right one is there: name the keys given here, not yet read, that begin as it does
      // (kSimilarPrefix characters: fill_level, periode, amplitude_deg; not a valid neighbour).
      constexpr std::size_t kSimilarPrefix = 4;
      std::string similar;
      if (t_.is_table())
        for (const auto& [k, v] : t_.as_table())
          if (!asked_.count(k) && k.size() >= kSimilarPrefix && key.size() >= kSimilarPrefix && k.compare(0, kSimilarPrefix, key, 0, kSimilarPrefix) == 0)
            similar += fmt::format("{}'{}'", similar.empty() ? "" : " or ", k);
      throw InputError(fmt::format("{}: [{}] is missing the required key '{}'{}", where(t_), section_, key,
                                   similar.empty() ? std::string() : fmt::format(" (is {} a misspelling of it?)", similar)));
    }
    return raw(key);
  }
  // Any key never asked for is an error: a typo must not silently fall back to a default.
  void finish() const {
    for (const auto& [key, value] : t_.as_table())
      if (!used_.count(key)) {
        std::string known;
        for (const auto& k : asked_) known += (known.empty() ? "" : ", ") + k;
        throw InputError(fmt::format("{}: unknown key '{}' in [{}]; known keys here: {}", where(value), key_name(key),
                                     section_.empty() ? "top level" : section_, known));
      }
  }
  const Value& value() const { return t_; }

 private:
  InputError type(const std::string& key, const Value& v, const std::string& expected) const {
    return InputError(fmt::format("{}: {} must be {}, got {}", where(v), key_name(key), expected, type_name(v)));
  }
  const Value& t_;
  std::string section_;
  std::string file_;
  std::set<std::string> used_;
  mutable std::set<std::string> asked_;  // every key this section reads, for the error listing
};

Eigen::Vector3d vec3(const std::vector<double>& v) {
  return Eigen::Vector3d(v[0], v[1], v.size() > 2 ? v[2] : 0.0);
}

// One [walls.motion] table (README.md, "Motion"). Angles in degrees, lengths in m, times in s.
engine::MotionSpec read_motion(const Value& v, const std::string& section, const std::string& path, const std::filesystem::path& folder, int d) {
  Reader r(v, section, path);
  engine::MotionSpec m;
  m.where = where(v);
  r.require("kind");
  m.kind = r.choice("kind", "", {"sinusoidal_translation", "sinusoidal_rotation", "constant_velocity", "constant_rotation",
                                 "constant_acceleration", "tabulated"});
  const bool rotation = m.kind == "sinusoidal_rotation" || m.kind == "constant_rotation";
  if (rotation || m.kind == "tabulated") {
    if (r.has("centre")) m.centre = vec3(r.numbers("centre", d));
  }
  if (rotation) {
    // 2D scenes rotate in the xy plane; 3D rotations need their axis.
    if (d == 2 && r.has("axis"))
      throw InputError(fmt::format("{}: {}.axis: a 2D rotation turns about z (the scene's plane is xy), so it takes no axis; "
                                   "remove the key", where(r.raw("axis")), section));
    m.axis = d == 2 ? Eigen::Vector3d::UnitZ() : vec3(r.numbers("axis", 3));
  } else if (m.kind != "tabulated") {
    m.axis = vec3(r.numbers("direction", d));
  }
  if (m.kind.rfind("sinusoidal", 0) == 0) {
    m.amplitude = r.number("amplitude");
    m.period = r.number("period");
    m.period_where = where(r.raw("period"));
    m.phase_deg = r.number("phase_deg", 0.0);
  } else if (m.kind == "constant_velocity" || m.kind == "constant_rotation") {
    m.speed = r.number("speed");
  } else if (m.kind == "constant_acceleration") {
    m.acceleration = r.number("acceleration");
  } else {
    const std::string file = r.string("file");
    if (file.empty()) throw InputError(fmt::format("{}: {}.file is empty: give the motion table's path", where(r.raw("file")), r.section()));
    m.file = std::filesystem::path(file).is_absolute() ? file : (folder / file).string();
  }
  m.ramp = r.number("ramp", 0.0);
  m.start = r.number("start", 0.0);
  r.finish();
  return m;
}

// "a.b.0.c=value": sets the value, creating tables on the way.
void apply_override(Value& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("--set {}: expected KEY=VALUE, for example --set simulation.l0=0.005", text));
  const std::string path = text.substr(0, eq);
  std::string value_text = text.substr(eq + 1);
  Value parsed;
  const auto parse_as = [&](const std::string& t) {
    std::istringstream in("v = " + t);
    return toml::parse(in, "--set " + path);
  };
  try {
    parsed = parse_as(value_text).as_table().at("v");
  } catch (const std::exception&) {
    try {  // a bare word is taken as a string: --set simulation.wall_model=erp
      parsed = parse_as("\"" + value_text + "\"").as_table().at("v");
    } catch (const std::exception&) {
      throw InputError(fmt::format("--set {}: '{}' is not a TOML value", path, value_text));
    }
  }
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  Value* node = &root;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& p = parts[k];
    const bool last = k + 1 == parts.size();
    if (node->is_array()) {
      char* end = nullptr;
      const long idx = std::strtol(p.c_str(), &end, 10);
      if (*end != '\0' || idx < 0 || idx >= static_cast<long>(node->as_array().size()))
        throw InputError(fmt::format("--set {}: '{}' is not an index of that array", path, p));
      node = &node->as_array()[static_cast<std::size_t>(idx)];
      if (last) *node = parsed;
      continue;
    }
    if (!node->is_table()) throw InputError(fmt::format("--set {}: '{}' is not a table", path, p));
    auto& table = node->as_table();
    if (last) {
      table[p] = parsed;
    } else {
      // A table the override creates carries the --set's name as its location, so that an error
      // about it (an unknown key) names the --set rather than "unknown file".
      if (!table.count(p)) table[p] = parse_as("{}").as_table().at("v");
      node = &table[p];
    }
  }
}

// Scene::as_run_text. Only well-formed parts are rewritten (the checks below report the rest).
std::string as_run(Value root, const Scene& scene, const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  auto absolute_file = [&](Value& table) {
    if (!table.is_table() || !table.contains("file") || !table.at("file").is_string()) return;
    const std::string file = table.at("file").as_string();
    if (file.empty()) return;  // refused below, with its line
    if (!fs::path(file).is_absolute()) table.as_table()["file"] = fs::absolute(folder / file).lexically_normal().string();
  };
  if (root.is_table() && root.contains("walls") && root.at("walls").is_array())
    for (Value& wall : root.as_table()["walls"].as_array()) {
      absolute_file(wall);
      if (!wall.is_table() || !wall.contains("motion")) continue;
      Value& motion = wall.as_table()["motion"];
      if (motion.is_array()) for (Value& part : motion.as_array()) absolute_file(part);
      else absolute_file(motion);
    }
  // The name defaults to the file's stem, which in a run folder is "scene": keep the run's.
  if (root.is_table() && !root.contains("name")) root.as_table()["name"] = fs::path(scene.path).stem().string();
  std::string text = fmt::format("# The scene as run: {}", scene.path);
  for (const std::string& o : scene.overrides) text += fmt::format(" --set {}", o);
  text += "\n# (overrides applied, file paths absolute; the file as written follows as comments)\n";
  text += toml::format(root);
  text += "\n# The scene file as written:\n";
  std::istringstream lines(scene.source_text);
  for (std::string line; std::getline(lines, line);) text += "# " + line + "\n";
  return text;
}

}  // namespace

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  Scene scene;
  scene.path = path;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: scene file not found", path));
  if (fs::is_directory(path, ec))
    throw InputError(fmt::format("{}: is a folder, not a scene file (give a .toml file, e.g. one in scenarios/)", path));
  {
    std::ifstream in(path);
    std::stringstream buffer;
    buffer << in.rdbuf();
    scene.source_text = buffer.str();
  }
  if (scene.source_text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(fmt::format("{}: scene file is empty; start from one in scenarios/", path));
  Value root;
  try {
    root = toml::parse(path);
  } catch (const toml::syntax_error& e) {
    // toml11 prints a multi-line report; keep its first location line.
    std::string msg = e.what();
    std::string location, note;
    const auto at = msg.find("--> ");
    if (at != std::string::npos) {
      location = msg.substr(at + 4, msg.find('\n', at) - at - 4);
      // toml11 prints the source lines it points at as " N | text" below the file name.
      std::vector<std::string> lines;
      for (std::size_t pos = msg.find('\n', at); pos != std::string::npos; pos = msg.find('\n', pos + 1)) {
        const std::size_t bar = msg.find(" | ", pos);
        if (bar == std::string::npos || msg.find('\n', pos + 1) < bar) continue;
        const std::string num = msg.substr(pos + 1, bar - pos - 1);
        if (num.find_first_not_of(" 0123456789") == std::string::npos && num.find_first_of("0123456789") != std::string::npos)
          lines.push_back(num.substr(num.find_first_of("0123456789")));
      }
      // A key given twice: toml11 points at the first definition, then at the second ("defined
      // twice"); the second is the line to fix.
      if (lines.size() >= 2 && msg.find("defined twice") != std::string::npos) {
        location += ":" + lines.back();
        note = fmt::format("; it was first given at line {}: a key appears once in a table", lines.front());
      } else if (!lines.empty()) {
        location += ":" + lines.front();
      }
    }
    const std::string first = msg.substr(0, msg.find('\n'));
    throw InputError(fmt::format("{}: malformed TOML ({}){}{}", path, first, location.empty() ? "" : " at " + location, note));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: cannot be read: {}", path, e.what()));
  }
  for (const std::string& o : overrides) apply_override(root, o);
  scene.overrides = overrides;
  const fs::path folder = fs::path(path).parent_path();
  scene.as_run_text = as_run(root, scene, folder);

  Reader top(root, "", path);
  const int version = top.integer("format", kFormatVersion);
  if (version != kFormatVersion)
    throw InputError(fmt::format("{}: format = {} is not supported; this slosh reads format {}", path, version, kFormatVersion));
  scene.name = top.string("name", fs::path(path).stem().string());
  if (!is_folder_name(scene.name))
    throw InputError(fmt::format("{}: name = \"{}\"{} names the default run folder, runs/NAME: give a name without '/' or '\\' "
                                 "that is not empty, \".\" or \"..\"", top.has("name") ? where(top.raw("name")) : path, scene.name,
                                 top.has("name") ? "" : " (the scene file's name)"));
  scene.dimension = top.integer("dimension", 2);
  if (scene.dimension != 2 && scene.dimension != 3)
    throw InputError(fmt::format("{}: dimension = {} must be 2 or 3", where(top.raw("dimension")), scene.dimension));
  const std::size_t d = static_cast<std::size_t>(scene.dimension);

  // [simulation]
  {
    if (!top.has("simulation")) throw InputError(fmt::format("{}: missing the [simulation] table (l0 and end_time)", path));
    Reader s(top.raw("simulation"), "simulation", path);
    scene.model.l0 = s.number("l0");
    scene.end_time = s.number("end_time");
    if (!(scene.end_time > 0.0) || !std::isfinite(scene.end_time))
      throw InputError(fmt::format("{}: simulation.end_time = {} must be a positive time in seconds", where(s.raw("end_time")), scene.end_time));
    scene.model.dt_max = s.number("dt_max", 0.0);
    if (s.has("dt_max")) scene.dt_max_where = where(s.raw("dt_max"));
    scene.model.wall_model = s.string("wall_model", "gstop");
    if (s.has("gravity")) {
      scene.gravity = vec3(s.numbers("gravity", d));
      scene.gravity_where = where(s.raw("gravity"));
    } else scene.gravity = d == 2 ? Eigen::Vector3d(0, -9.81, 0) : Eigen::Vector3d(0, 0, -9.81);
    s.finish();
  }
  // [fluid] and [fluid.region]
  {
    if (!top.has("fluid")) throw InputError(fmt::format("{}: missing the [fluid] table", path));
    Reader f(top.raw("fluid"), "fluid", path);
    scene.fluid.density = f.number("density", 1000.0);
    scene.fluid.kinematic_viscosity = f.number("viscosity", 1.0e-6);
    scene.initial_pressure = f.choice("initial_pressure", "hydrostatic", {"hydrostatic", "zero"}) == "zero"
                                 ? engine::InitialPressure::zero : engine::InitialPressure::hydrostatic;
    scene.initial_velocity_from_tank = f.choice("initial_velocity", "tank", {"tank", "rest"}) == "tank";
    Reader r(f.require("region"), "fluid.region", path);
    const std::string kind = r.choice("kind", "tank", {"tank", "box", "vessel"});
    if (kind == "box") {
      scene.region.kind = engine::FluidRegion::Kind::box;
      scene.region.min = vec3(r.numbers("min", d));
      scene.region.max = vec3(r.numbers("max", d));
    } else {
      scene.region.kind = kind == "vessel" ? engine::FluidRegion::Kind::vessel : engine::FluidRegion::Kind::tank;
      if (kind == "vessel") {
        scene.region_vessel = r.string("wall");
        scene.region_where = where(r.raw("wall"));
      }
      scene.region.fill_height = r.number("fill_height");
      scene.fill_height_where = where(r.raw("fill_height"));
      scene.region.surface_slope = r.number("surface_slope", 0.0);
      if (r.has("slope_origin")) { scene.region.slope_origin = r.number("slope_origin"); scene.region_slope_origin_set = true; }
      if (!std::isfinite(scene.region.surface_slope) || std::abs(scene.region.surface_slope) > 1.0)
        throw InputError(fmt::format("{}: fluid.region.surface_slope = {} must lie in [-1, 1] (a tilt of at most 45 degrees)", path, scene.region.surface_slope));
    }
    r.finish();
    f.finish();
  }
  // [[walls]]
  {
    if (!top.has("walls") || !top.raw("walls").is_array() || top.raw("walls").as_array().empty())
      throw InputError(fmt::format("{}: the scene needs at least one [[walls]] entry (the tank)", path));
    int k = 0;
    for (const Value& wv : top.raw("walls").as_array()) {
      Reader w(wv, fmt::format("walls.{}", k), path);
      WallSpec spec;
      spec.where = where(wv);
      spec.name = w.string("name", fmt::format("wall{}", k));
      if (!is_plain_name(spec.name))
        throw InputError(fmt::format("{}: walls.{}.name = \"{}\": a wall name is made of letters, digits, '_' and '-' (it heads the "
                                     "probes.csv columns of its motion and loads)", where(w.raw("name")), k, spec.name));
      if (spec.name == "particles")
        throw InputError(fmt::format("{}: walls.{}.name = \"particles\" is the name of the particles' grid in frames.xdmf, where each "
                                     "wall is shown by its name: give the wall another name", where(w.raw("name")), k));
      // A shape of the other dimension gets its counterpart named (a newcomer's first 3D scene
      // often starts from a 2D one).
      if (w.has("shape") && w.raw("shape").is_string()) {
        const std::string asked = w.raw("shape").as_string().str;
        if (d == 3 && asked == "polygon")
          throw InputError(fmt::format("{}: walls.{}.shape = \"polygon\" is a 2D wall; in 3D use \"prism\" (a polygon in x-z extruded "
                                       "along y over y_range), \"box\" or \"mesh\"", where(w.raw("shape")), k));
        if (d == 2 && (asked == "prism" || asked == "mesh"))
          throw InputError(fmt::format("{}: walls.{}.shape = \"{}\" is a 3D wall; in 2D use \"polygon\" (its cross-section) or \"box\"",
                                       where(w.raw("shape")), k, asked));
      }
      spec.shape = w.choice("shape", "box", d == 2 ? std::vector<std::string>{"box", "polygon"}
                                                    : std::vector<std::string>{"box", "prism", "mesh"});
      if (spec.shape == "box") {
        spec.min = vec3(w.numbers("min", d));
        spec.max = vec3(w.numbers("max", d));
        if (((spec.max - spec.min).head(d).array() <= 0.0).any())
          throw InputError(fmt::format("{}: wall '{}': max must exceed min on every axis", spec.where, spec.name));
      } else if (spec.shape == "polygon" || spec.shape == "prism") {
        const Value& verts = w.require("vertices");
        if (!verts.is_array()) throw InputError(fmt::format("{}: walls.{}.vertices must be an array of [x, y] pairs", where(verts), k));
        for (const Value& p : verts.as_array()) {
          if (!p.is_array() || p.as_array().size() != 2)
            throw InputError(fmt::format("{}: walls.{}.vertices: each vertex is a pair [{}]", where(p), k, spec.shape == "prism" ? "x, z" : "x, y"));
          double xy[2];
          for (int c = 0; c < 2; ++c) {
            const Value& e = p.as_array()[static_cast<std::size_t>(c)];
            if (!e.is_floating() && !e.is_integer()) throw InputError(fmt::format("{}: walls.{}.vertices: coordinates must be numbers", where(e), k));
            xy[c] = e.is_floating() ? w.finite("vertices", e, e.as_floating()) : static_cast<double>(e.as_integer());
          }
          spec.vertices.emplace_back(xy[0], xy[1]);
        }
        if (spec.vertices.size() < 2 || (spec.shape == "prism" && spec.vertices.size() < 3))
          throw InputError(fmt::format("{}: wall '{}' needs at least {} vertices", spec.where, spec.name, spec.shape == "prism" ? 3 : 2));
        if (spec.shape == "polygon") spec.is_closed = w.boolean("closed", true);
        check_outline(spec, spec.shape == "prism" || spec.is_closed);
        if (spec.shape == "prism") {
          const auto extent = w.numbers("y_range", 2);
          spec.y0 = extent[0];
          spec.y1 = extent[1];
          if (!(spec.y1 > spec.y0)) throw InputError(fmt::format("{}: wall '{}': y_range must be increasing", spec.where, spec.name));
        }
      } else {
        const std::string file = w.string("file");
        if (file.empty()) throw InputError(fmt::format("{}: walls.{}.file is empty: give the mesh file's path", where(w.raw("file")), k));
        spec.file = fs::path(file).is_absolute() ? file : (folder / file).string();
        spec.scale = w.number("scale", 1.0);
        spec.is_closed = w.boolean("closed", true);
      }
      if (w.has("motion")) {
        const Value& mv = w.raw("motion");
        std::vector<const Value*> parts;
        if (mv.is_table()) parts.push_back(&mv);
        else if (mv.is_array()) for (const Value& e : mv.as_array()) parts.push_back(&e);
        else throw InputError(fmt::format("{}: walls.{}.motion must be a table [walls.motion] or an array [[walls.motion]]", where(mv), k));
        int m = 0;
        for (const Value* part : parts) {
          spec.motion.push_back(read_motion(*part, fmt::format("walls.{}.motion{}", k, mv.is_array() ? fmt::format(".{}", m) : ""), path, folder, d));
          ++m;
        }
      }
      w.finish();
      // Probes and the vessel region name walls, so a name must say which one.
      for (const WallSpec& other : scene.walls)
        if (other.name == spec.name)
          throw InputError(fmt::format("{}: walls.{}.name = \"{}\"{} is taken by an earlier wall ({}); give each wall its own name",
                                       spec.where, k, spec.name, w.has("name") ? "" : " (the default name of an unnamed wall)", other.where));
      scene.walls.push_back(std::move(spec));
      ++k;
    }
  }
  // [model]
  if (top.has("model")) {
    Reader m(top.raw("model"), "model", path);
    engine::ModelOptions& o = scene.model;
    o.re_ratio = m.number("re_ratio", o.re_ratio);
    o.neighbour_skin = m.number("neighbour_skin", o.neighbour_skin);
    o.reorder_interval = m.integer("reorder_interval", o.reorder_interval);
    o.wall_reuse_distance = m.number("wall_reuse_distance", o.wall_reuse_distance);
    o.courant = m.number("courant", o.courant);
    if (m.has("courant")) scene.courant_where = where(m.raw("courant"));
    {
      const std::string rp = m.choice("reference_packing", "auto", {"auto", "close_packed", "lattice"});
      o.reference_packing = rp == "lattice" ? engine::Packing::lattice : rp == "close_packed" ? engine::Packing::close_packed : engine::Packing::automatic;
    }
    o.seed_packing = m.choice("seed_packing", "lattice", {"lattice", "close_packed"}) == "lattice" ? engine::Packing::lattice : engine::Packing::close_packed;
    o.reference_ramp_time = m.number("reference_ramp_time", o.reference_ramp_time);
    o.viscous_dt_ratio = m.number("viscous_dt_ratio", o.viscous_dt_ratio);
    o.viscosity = m.boolean("viscosity", o.viscosity);
    o.collision = m.boolean("collision", o.collision);
    o.artificial_viscosity = m.boolean("artificial_viscosity", o.artificial_viscosity);
    o.gamma = m.number("gamma", o.gamma);
    o.divergence = m.choice("divergence", "lattice", {"lattice", "gradient"}) == "lattice" ? engine::Divergence::lattice : engine::Divergence::gradient;
    o.gradient_reference = m.choice("gradient_reference", "minimum", {"particle", "minimum"}) == "particle" ? engine::GradientReference::particle : engine::GradientReference::neighbour_minimum;
    o.ppe_laplacian = m.choice("ppe_laplacian", "standard", {"standard", "refined"}) == "refined" ? engine::Laplacian::refined : engine::Laplacian::standard;
    o.viscous_laplacian = m.choice("viscous_laplacian", "standard", {"standard", "refined"}) == "refined" ? engine::Laplacian::refined : engine::Laplacian::standard;
    const std::string solver = m.choice("ppe_solver", "auto", {"auto", "cg", "bicgstab"});
    o.solver = solver == "cg" ? engine::PpeSolver::cg : solver == "bicgstab" ? engine::PpeSolver::bicgstab : engine::PpeSolver::automatic;
    const std::string pre = m.choice("ppe_preconditioner", "auto", {"auto", "jacobi", "ic", "ilu", "amg"});
    o.preconditioner = pre == "ic" ? engine::Preconditioner::incomplete_cholesky : pre == "ilu" ? engine::Preconditioner::incomplete_lu
                     : pre == "amg" ? engine::Preconditioner::amg
                     : pre == "jacobi" ? engine::Preconditioner::jacobi : engine::Preconditioner::automatic;
    o.ppe_tolerance = m.number("ppe_tolerance", o.ppe_tolerance);
    o.ppe_max_iterations = m.integer("ppe_max_iterations", o.ppe_max_iterations);
    o.amg_reuse_steps = m.integer("amg_reuse_steps", o.amg_reuse_steps);
    o.clamp_negative_pressure = m.boolean("clamp_negative_pressure", o.clamp_negative_pressure);
    o.beta1 = m.number("beta1", o.beta1);
    o.beta2 = m.number("beta2", o.beta2);
    o.surface_asymmetry = m.number("surface_asymmetry", o.surface_asymmetry);
    o.sparse_surface = m.number("sparse_surface", o.sparse_surface);
    o.collision_distance = m.number("collision_distance", o.collision_distance);
    o.collision_b = m.number("collision_b", o.collision_b);
    o.av_alpha = m.number("av_alpha", o.av_alpha);
    o.av_sound_speed = m.number("av_sound_speed", o.av_sound_speed);
    o.gradient_fallback_ratio = m.number("gradient_fallback_ratio", o.gradient_fallback_ratio);
    o.stamp = m.choice("stamp", o.stamp, {"paper", "layered"});
    o.wall_guard_distance = m.number("wall_guard_distance", o.wall_guard_distance);
    m.finish();
  }
  if (scene.region.kind == engine::FluidRegion::Kind::vessel) {
    for (std::size_t w = 0; w < scene.walls.size(); ++w)
      if (scene.walls[w].name == scene.region_vessel) scene.region.vessel_wall = static_cast<int>(w);
    if (scene.region.vessel_wall < 0)
      throw InputError(fmt::format("{}: fluid.region.wall = \"{}\" names no wall (the vessel whose cavity holds the fluid)", scene.region_where, scene.region_vessel));
  }
  // [output]
  if (top.has("output")) {
    Reader out(top.raw("output"), "output", path);
    // An output interval (it caps the step): at least engine::kShortestStep, its place kept for build_setup.
    auto interval = [&](const char* key, double& value, std::string& at) {
      value = out.number(key, value);
      if (!out.has(key)) return;
      at = where(out.raw(key));
      if (!(value >= engine::kShortestStep))
        throw InputError(fmt::format("{}: output.{} = {} must be a time of at least {} s (a million a second): the step is capped at "
                                     "the interval, and a pressure solve of shorter steps is not what slosh is made for",
                                     at, key, value, engine::kShortestStep));
    };
    interval("frame_interval", scene.frame_interval, scene.frame_interval_where);
    if (out.has("frame_times")) {
      const Value& v = out.raw("frame_times");
      scene.frame_times_where = where(v);
      if (!v.is_array()) throw InputError(fmt::format("{}: output.frame_times must be an array of times in seconds", where(v)));
      scene.frame_times = out.numbers("frame_times", v.as_array().size());
      for (double t : scene.frame_times)
        if (!(t >= 0.0)) throw InputError(fmt::format("{}: output.frame_times: {} is not a time >= 0 s", where(v), t));
      std::sort(scene.frame_times.begin(), scene.frame_times.end());
    }
    interval("probe_interval", scene.probe_interval, scene.probe_interval_where);
    out.finish();
  }
  // [[probes]]
  if (top.has("probes")) {
    if (!top.raw("probes").is_array()) throw InputError(fmt::format("{}: probes must be written as [[probes]] tables", path));
    int k = 0;
    std::set<std::string> names;
    for (const Value& pv : top.raw("probes").as_array()) {
      Reader p(pv, fmt::format("probes.{}", k), path);
      engine::ProbeDefinition probe;
      probe.where = where(pv);
      probe.name = p.string("name");
      const std::string name_at = where(p.raw("name"));
      if (!is_plain_name(probe.name))
        throw InputError(fmt::format("{}: probes.{}.name = \"{}\": a probe name is made of letters, digits, '_' and '-' (it heads a "
                                     "probes.csv column and names its plot)", name_at, k, probe.name));
      if (probe.name == "time")
        throw InputError(fmt::format("{}: probes.{}.name = \"time\" is probes.csv's first column; name the probe otherwise", name_at, k));
      for (const WallSpec& w : scene.walls)
        if (w.name == probe.name)
          throw InputError(fmt::format("{}: probes.{}.name = \"{}\" is also a wall's name ({}), whose motion columns it would be read "
                                       "with; give the probe its own name", name_at, k, probe.name, w.where));
      if (!names.insert(probe.name).second)
        throw InputError(fmt::format("{}: probes.{}.name = \"{}\" is taken by an earlier probe; give each probe its own name", name_at, k, probe.name));
      probe.kind = p.choice("kind", "pressure", {"pressure", "wave_gauge", "force"});
      auto wall_named = [&](const std::string& key, const std::string& name) {
        for (const auto& w : scene.walls)
          if (w.name == name) return;
        std::string list;
        for (const auto& w : scene.walls) list += (list.empty() ? "'" : ", '") + w.name + "'";
        throw InputError(fmt::format("{}: probes.{}.{} = \"{}\" names no wall; the walls are {}", where(p.raw(key)), k, key, name, list));
      };
      if (probe.kind == "force") {
        probe.wall = p.string("wall");
        wall_named("wall", probe.wall);
        if (p.has("centre")) probe.centre = vec3(p.numbers("centre", d));
      } else {
        if (p.has("frame")) {
          probe.frame = p.string("frame");
          if (probe.frame == "world") probe.frame.clear();
          else wall_named("frame", probe.frame);
        }
        if (probe.kind == "pressure") {
          probe.position = vec3(p.numbers("position", d));
          probe.radius = p.number("radius", 0.0);
          if (probe.radius < 0.0) throw InputError(fmt::format("{}: probes.{}.radius must be >= 0 m (0 = re)", where(pv), k));
        } else {
          probe.start = vec3(p.numbers("start", d));
          probe.end = vec3(p.numbers("end", d));
          if (!((probe.end - probe.start).norm() > 0.0))
            throw InputError(fmt::format("{}: probes.{}: a wave gauge needs start and end at different points (the line it measures along)", where(pv), k));
        }
      }
      p.finish();
      scene.probes.push_back(std::move(probe));
      ++k;
    }
  }
  // [render]: the renderer's camera and style (README.md, "Rendering"); render/settings.cpp checks
  // its keys, and `slosh run` calls that check before it starts.
  if (top.has("render")) top.raw("render");
  top.finish();
  // Where a dotted key was given (file:line, or the --set that gave it), for the checks made after
  // parsing; the file alone when the key took its default.
  auto where_key = [&](const std::string& dotted) {
    const Value* node = &root;
    std::stringstream parts(dotted);
    for (std::string part; std::getline(parts, part, '.');) {
      if (!node->is_table() || !node->contains(part)) return path;
      node = &node->as_table().at(part);
    }
    return where(*node);
  };
  try {
    engine::validate(scene.model, scene.fluid);
  } catch (const InputError& e) {
    // The engine's messages start with the key ("simulation.l0 = -0.01 is not allowed: ...").
    const std::string what = e.what();
    const auto eq = what.find(" = ");
    throw InputError(fmt::format("{}: {}", eq == std::string::npos ? path : where_key(what.substr(0, eq)), what));
  }
  {
    const auto known = engine::wall_model_names();
    if (std::find(known.begin(), known.end(), scene.model.wall_model) == known.end())
      throw InputError(fmt::format("{}: simulation.wall_model = \"{}\" is unknown; use \"gstop\" or \"erp\"", where_key("simulation.wall_model"),
                                   scene.model.wall_model));
  }
  return scene;
}

}  // namespace slosh::scene
