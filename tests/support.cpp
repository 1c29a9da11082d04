#include "support.hpp"

#include <cmath>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace slosh::test {

std::string temp_dir() {
  static const std::string dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("slosh-tests-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

geometry::TriangleMesh uv_sphere(double r, int seg, int rings) {
  geometry::TriangleMesh m;
  m.vertices.emplace_back(0, 0, -r);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < seg; ++j) {
      const double th = M_PI * i / rings - M_PI / 2, ph = 2 * M_PI * j / seg;
      m.vertices.emplace_back(r * std::cos(th) * std::cos(ph), r * std::cos(th) * std::sin(ph), r * std::sin(th));
    }
  m.vertices.emplace_back(0, 0, r);
  const int top = static_cast<int>(m.vertices.size()) - 1;
  auto at = [&](int i, int j) { return 1 + (i - 1) * seg + (j % seg); };
  for (int j = 0; j < seg; ++j) m.triangles.push_back({0, at(1, j + 1), at(1, j)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < seg; ++j) {
      m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  for (int j = 0; j < seg; ++j) m.triangles.push_back({top, at(rings - 1, j), at(rings - 1, j + 1)});
  return m;
}

}  // namespace slosh::test
