#include "render/run_fixture.hpp"

#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <fmt/format.h>

namespace slosh::test {
namespace {

void attribute(hid_t loc, const char* name, hid_t type, const void* value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, value);
  H5Aclose(a);
  H5Sclose(space);
}

void dataset(hid_t loc, const char* name, hid_t type, const void* data, hsize_t rows, hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t set = H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (rows > 0) H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(set);
  H5Sclose(space);
}

}  // namespace

std::string write_run(const std::string& folder, const SyntheticRun& run) {
  std::filesystem::create_directories(folder);
  {
    output::FrameWriter writer(folder);
    for (const auto& f : run.frames) writer.write(f);
  }
  std::ofstream(folder + "/scene.toml") << fmt::format("dimension = {}\n[simulation]\nl0 = {}\n", run.dimension, run.l0);
  if (!run.write_attributes) return folder;
  const hid_t file = H5Fopen((folder + "/frames.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  attribute(file, "dimension", H5T_NATIVE_INT, &run.dimension);
  attribute(file, "l0", H5T_NATIVE_DOUBLE, &run.l0);
  const hid_t walls = H5Gcreate2(file, "/walls", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (std::size_t w = 0; w < run.walls.size(); ++w) {
    const auto& wall = run.walls[w];
    const hid_t g = H5Gcreate2(walls, fmt::format("{:02d}", w).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, wall.name.size() + 1);
    attribute(g, "name", str, wall.name.c_str());
    H5Tclose(str);
    const std::uint8_t closed = wall.is_closed;
    attribute(g, "closed", H5T_NATIVE_UINT8, &closed);
    dataset(g, "vertices", H5T_NATIVE_DOUBLE, wall.vertices.data(), wall.vertices.size() / 3, 3);
    dataset(g, "faces", H5T_NATIVE_INT, wall.faces.data(), wall.faces.size() / wall.face_size, wall.face_size);
    H5Gclose(g);
  }
  H5Gclose(walls);
  for (std::size_t k = 0; k < run.wall_poses.size(); ++k) {
    const hid_t g = H5Gopen2(file, fmt::format("/frames/{:06d}", k).c_str(), H5P_DEFAULT);
    dataset(g, "wall_pose", H5T_NATIVE_DOUBLE, run.wall_poses[k].data(), run.wall_poses[k].size() / 12, 12);
    H5Gclose(g);
  }
  H5Fclose(file);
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
