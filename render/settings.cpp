// The scene's [render] table. toml11 stays behind this file in render/ (STYLE.md, point 10), as
// it stays behind scene/scene.cpp for the rest of the scene.
#include "render/commands.hpp"

#include "core/error.hpp"
#include "render/camera.hpp"

#include <toml.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

namespace slosh::render {
namespace {

// The field a scene colours by when its [render] table names none (RenderOptions' default).
constexpr const char* kDefaultField = "pressure";

std::string where(const toml::value& v, const std::string& file) {
  const toml::source_location loc = v.location();
  return loc.line() == 0 ? file : fmt::format("{}:{}", file, loc.line());
}

double number(const toml::value& v, const std::string& key, const std::string& file) {
  // As the scene reader: toml11 reads 1e400 as the largest double; that, inf and nan are refused.
  if (v.is_floating() && (!std::isfinite(v.as_floating()) || std::abs(v.as_floating()) >= std::numeric_limits<double>::max()))
    throw InputError(fmt::format("{}: {} is not a finite number within a double's range (about 1.8e308)", where(v, file), key));
  if (v.is_floating()) return v.as_floating();
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  throw InputError(fmt::format("{}: {} must be a number", where(v, file), key));
}

std::string string(const toml::value& v, const std::string& key, const std::string& file) {
  if (!v.is_string()) throw InputError(fmt::format("{}: {} must be a string in quotes", where(v, file), key));
  return v.as_string().str;
}

template <std::size_t N>
std::array<double, N> numbers(const toml::value& v, const std::string& key, const std::string& file) {
  if (!v.is_array() || v.as_array().size() != N)
    throw InputError(fmt::format("{}: {} must be an array of {} numbers", where(v, file), key, N));
  std::array<double, N> out;
  for (std::size_t i = 0; i < N; ++i) out[i] = number(v.as_array()[i], key, file);
  return out;
}

void reject_unknown(const toml::value& table, const std::set<std::string>& known, const std::string& section, const std::string& file) {
  for (const auto& [key, value] : table.as_table())
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(fmt::format("{}: unknown key '{}.{}' ([{}] reads {})", where(value, file), section, key, section, list));
    }
}

}  // namespace

namespace {
SceneRender from_root(const toml::value& root, const std::string& path);
}

SceneRender read_scene_render(const std::string& path) {
  if (!std::filesystem::exists(path)) return {};
  toml::value root;
  try {
    root = toml::parse(path);
  } catch (const toml::syntax_error& e) {
    const std::string msg = e.what();
    throw InputError(fmt::format("{}: malformed TOML: {}", path, msg.substr(0, msg.find('\n'))));
  }
  return from_root(root, path);
}

SceneRender read_scene_render_text(const std::string& text, const std::string& name) {
  toml::value root;
  try {
    std::istringstream in(text);
    root = toml::parse(in, name);
  } catch (const toml::syntax_error& e) {
    const std::string msg = e.what();
    throw InputError(fmt::format("{}: malformed TOML: {}", name, msg.substr(0, msg.find('\n'))));
  }
  return from_root(root, name);
}

namespace {
SceneRender from_root(const toml::value& root, const std::string& path) {
  SceneRender out;
  if (root.contains("dimension") && root.at("dimension").is_integer()) out.dimension = static_cast<int>(root.at("dimension").as_integer());
  if (root.contains("simulation") && root.at("simulation").is_table() && root.at("simulation").contains("l0")) {
    const toml::value& l0 = root.at("simulation").at("l0");
    if (l0.is_floating() || l0.is_integer()) out.l0 = number(l0, "simulation.l0", path);
  }
  if (!root.contains("render")) return out;
  const toml::value& r = root.at("render");
  if (!r.is_table()) throw InputError(fmt::format("{}: [render] must be a table", where(r, path)));
  reject_unknown(r, {"mode", "field", "range", "walls", "width", "height", "time_stamp", "colorbar", "camera"}, "render", path);
  RenderSettings& s = out.settings;
  for (const auto& [key, v] : r.as_table()) {
    const std::string name = "render." + key;
    if (key == "mode") s.mode = string(v, name, path), parse_mode(*s.mode, where(v, path) + ": " + name);
    if (key == "field") s.field = string(v, name, path), parse_field(*s.field, where(v, path) + ": " + name);
    if (key == "walls") s.walls = string(v, name, path), parse_walls(*s.walls, where(v, path) + ": " + name);
    if (key == "range") {
      s.range = numbers<2>(v, name, path);
      if (!((*s.range)[1] > (*s.range)[0])) throw InputError(fmt::format("{}: {} must be [min, max] with max > min", where(v, path), name));
    }
    if (key == "width" || key == "height") {
      if (!v.is_integer() || v.as_integer() < 1 || v.as_integer() > 8192)
        throw InputError(fmt::format("{}: {} must be an integer number of pixels in 1..8192", where(v, path), name));
      (key == "width" ? s.width : s.height) = static_cast<int>(v.as_integer());
    }
    if (key == "time_stamp" || key == "colorbar") {
      if (!v.is_boolean()) throw InputError(fmt::format("{}: {} must be true or false", where(v, path), name));
      (key == "time_stamp" ? s.draw_time : s.draw_colorbar) = v.as_boolean();
    }
  }
  if (r.contains("camera")) {
    const toml::value& c = r.at("camera");
    if (!c.is_table()) throw InputError(fmt::format("{}: [render.camera] must be a table", where(c, path)));
    reject_unknown(c, {"preset", "position", "target", "up", "fov_deg", "ride_with"}, "render.camera", path);
    for (const auto& [key, v] : c.as_table()) {
      const std::string name = "render.camera." + key;
      if (key == "preset") {
        // Checked here, against the scene's dimension, so that `slosh run --render` refuses a
        // camera it cannot use before it runs (make_camera checks the same again).
        s.preset = string(v, name, path);
        check_camera_preset(*s.preset, out.dimension, fmt::format("{}: {} = '{}'", where(v, path), name, *s.preset));
      }
      if (key == "ride_with") {
        s.ride_with = string(v, name, path);
        if (*s.ride_with != "world" && *s.ride_with != "tank")
          throw InputError(fmt::format("{}: {} = '{}' is unknown (choose \"world\" or \"tank\")", where(v, path), name, *s.ride_with));
      }
      if (key == "position") s.position = numbers<3>(v, name, path);
      if (key == "target") s.target = numbers<3>(v, name, path);
      if (key == "up") s.up = numbers<3>(v, name, path);
      if (key == "fov_deg") {
        s.fov_deg = number(v, name, path);
        if (!(*s.fov_deg > 0.0 && *s.fov_deg < 179.0)) throw InputError(fmt::format("{}: {} must lie in (0, 179) degrees", where(v, path), name));
      }
    }
  }
  return out;
}
}  // namespace

RenderOptions resolve(const RenderSettings& scene, const RenderSettings& cli) {
  auto pick = [](const auto& a, const auto& b) { return b ? b : a; };
  RenderOptions o;
  if (auto v = pick(scene.mode, cli.mode)) o.mode = parse_mode(*v, "render");
  if (auto v = pick(scene.field, cli.field)) o.field = parse_field(*v, "render");
  if (auto v = pick(scene.walls, cli.walls)) o.walls = parse_walls(*v, "render");
  if (auto v = pick(scene.range, cli.range)) o.range = *v;
  if (auto v = pick(scene.width, cli.width)) o.width = *v;
  if (auto v = pick(scene.height, cli.height)) o.height = *v;
  if (auto v = pick(scene.draw_time, cli.draw_time)) o.draw_time = *v;
  if (auto v = pick(scene.draw_colorbar, cli.draw_colorbar)) o.draw_colorbar = *v;
  if (auto v = pick(scene.preset, cli.preset)) o.camera.preset = *v;
  if (auto v = pick(scene.ride_with, cli.ride_with)) {
    if (*v != "world" && *v != "tank") throw InputError(fmt::format("ride_with '{}' is unknown (choose world or tank)", *v));
    o.camera.ride_with_tank = *v == "tank";
  }
  if (auto v = pick(scene.range, cli.range); v && !((*v)[1] > (*v)[0]))
    throw InputError(fmt::format("range {},{}: must be MIN,MAX with MAX > MIN", (*v)[0], (*v)[1]));
  o.camera.position = pick(scene.position, cli.position);
  o.camera.target = pick(scene.target, cli.target);
  o.camera.up = pick(scene.up, cli.up);
  if (auto v = pick(scene.fov_deg, cli.fov_deg)) o.camera.fov_deg = *v;
  // A preset named on the command line replaces the scene's explicit camera placement.
  if (cli.preset && !cli.position) o.camera.position.reset();
  if (cli.preset && !cli.target) o.camera.target.reset();
  if (cli.preset && !cli.up) o.camera.up.reset();
  // A field named on the command line drops the scene's range, which is in the scene field's unit
  // (a speed range of 0..0.05 m/s saturated every particle of a pressure render).
  if (cli.field && !cli.range && *cli.field != scene.field.value_or(kDefaultField)) o.range.reset();
  return o;
}

}  // namespace slosh::render
