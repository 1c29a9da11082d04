#include "render/run_fixture.hpp"

#include <filesystem>
#include <fstream>
#include <fmt/format.h>

namespace slosh::test {

std::string write_run(const std::string& folder, const SyntheticRun& run) {
  std::filesystem::create_directories(folder);
  {
    // The writer's own header and poses (output/frame_writer), read back by output::RunReader.
    output::FrameWriter writer(folder);
    if (run.write_attributes) {
      std::vector<output::WallGeometry> walls;
      for (const auto& w : run.walls) walls.push_back({w.name, w.is_closed, w.face_size, w.vertices, w.faces});
      writer.write_header(run.dimension, run.l0, walls);
    }
    for (std::size_t k = 0; k < run.frames.size(); ++k) {
      output::Frame f = run.frames[k];
      if (run.write_attributes && k < run.wall_poses.size()) f.wall_pose = run.wall_poses[k];
      writer.write(f);
    }
  }
  std::ofstream(folder + "/scene.toml") << fmt::format("dimension = {}\n[simulation]\nl0 = {}\n", run.dimension, run.l0);
  return folder;
}

output::RunWall box_wall(double x0, double y0, double z0, double x1, double y1, double z1) {
  output::RunWall w;
  w.name = "tank";
  w.is_closed = true;
  const double lo[3] = {x0, y0, z0}, hi[3] = {x1, y1, z1};
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a) w.vertices.push_back((k >> a) & 1 ? hi[a] : lo[a]);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) w.faces.insert(w.faces.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  return w;
}

output::RunWall rectangle_wall_2d(double x0, double y0, double x1, double y1) {
  output::RunWall w;
  w.name = "tank";
  w.is_closed = true;
  w.face_size = 2;
  w.vertices = {x0, y0, 0, x1, y0, 0, x1, y1, 0, x0, y1, 0};
  w.faces = {0, 1, 1, 2, 2, 3, 3, 0};
  return w;
}

}  // namespace slosh::test
