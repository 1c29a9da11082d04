#pragma once
// Off-screen rendering of run frames (README "Rendering"): fluid particles as shaded spheres or as
// a smoothed liquid surface, the walls in their pose at each time, a colour bar and a time stamp,
// drawn headless (OSMesa, llvmpipe) into RGBA images. Reads what runs write (output/); nothing
// depends on render except the command line.
#include "output/run_reader.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace slosh::render {

using Vec3 = std::array<double, 3>;

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // width x height x 4, row 0 at the top
  Image() = default;
  Image(int w, int h, std::array<std::uint8_t, 4> fill = {0, 0, 0, 255});
  std::uint8_t* pixel(int x, int y) { return &rgba[4 * (static_cast<std::size_t>(y) * width + x)]; }
  const std::uint8_t* pixel(int x, int y) const { return &rgba[4 * (static_cast<std::size_t>(y) * width + x)]; }
};

enum class Mode { spheres, surface };
enum class Field { pressure, speed, free_surface, none };
enum class WallStyle { opaque, translucent, edges, none };

struct CameraOptions {
  std::string preset;                         // front | side | top | iso; "" = front in 2D, iso in 3D
  std::optional<Vec3> position, target, up;   // m; given ones replace the preset's
  double fov_deg = 40.0;                      // vertical field of view, degrees
  bool ride_with_tank = false;                // position/target/up in wall 0's body frame, moved by its pose
};

struct RenderOptions {
  Mode mode = Mode::spheres;
  Field field = Field::pressure;
  std::optional<std::array<double, 2>> range;  // colour range in the field's unit; unset = from the data
  WallStyle walls = WallStyle::translucent;
  int width = 1280, height = 720;              // px
  CameraOptions camera;
  bool draw_time = true;
  bool draw_colorbar = true;                   // sphere mode with a field only
};

// What is the same for every frame of a run.
struct RunGeometry {
  int dimension = 3;                     // 2: z = 0, viewed along -z, discs and lines
  double l0 = 0.0;                       // m; particles are drawn with radius l0 / 2
  std::vector<output::RunWall> walls;    // body frame
  Vec3 bounds_min{}, bounds_max{};       // m, world, walls at their first pose and frame 0's fluid
};

class Renderer {
 public:
  Renderer(RunGeometry geometry, RenderOptions options);  // creates the headless GL context
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  // The image of one frame: the scene, then the time stamp and colour bar.
  Image render(const output::RunFrame& frame);
  // width x height, row 0 at the top: 1 where a fluid particle covers the pixel (walls ignored).
  std::vector<std::uint8_t> fluid_mask(const output::RunFrame& frame);
  const RenderOptions& options() const;
  const RunGeometry& geometry() const;
  std::string gl_description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The field's value for each fluid particle (type 0) of a frame: Pa, m/s, or 0/1.
std::vector<double> field_values(Field field, const output::Frame& frame);
// The 0.5 % and 99.5 % quantiles of values (so a few pressure spikes do not wash the colours
// out), widened to a non-empty interval; [0, 1] when values is empty.
std::array<double, 2> quantile_range(std::vector<double> values);

// Names as written in scene files and on the command line; InputError lists the choices.
Mode parse_mode(const std::string& name, const std::string& where);
Field parse_field(const std::string& name, const std::string& where);
WallStyle parse_walls(const std::string& name, const std::string& where);
const char* field_title(Field field);  // "pressure [Pa]"

}  // namespace slosh::render
