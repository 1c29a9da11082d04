#pragma once
// Reads a run folder's frames.h5 back for tools that only look (rendering): the index of complete
// frames, each frame's particle fields and wall poses, and the run's walls, dimension and l0.
// Every failure is an InputError that names the file and the frame or dataset, and says what to do.
//
// Layout (README "Run folder"): root attributes dimension (int), l0 (double, m); /walls/NN with
// attributes name, closed and datasets vertices (V x 3, m, body frame) and faces (F x 3 or F x 2
// int32); /frames/NNNNNN/wall_pose (W x 12: R row-major, then t; x_world = R x_body + t).
// Runs written before walls and poses were stored have none of these: walls() is then empty,
// dimension() and l0() are 0, and a frame's wall_pose is empty (identity).
#include "output/frame_writer.hpp"

#include <string>
#include <vector>

namespace slosh::output {

struct RunWall {
  std::string name;
  bool is_closed = false;
  std::vector<double> vertices;  // m, V x 3 row-major, body frame (its pose at t = 0); z = 0 in 2D
  std::vector<int> faces;        // F x face_size vertex indices
  int face_size = 3;             // 3: triangles (3D), 2: segments (2D)
};

struct RunFrame {
  Frame particles;
  std::vector<double> wall_pose;  // W x 12 (R row-major, t), empty when the run stored none
};

class RunReader {
 public:
  // Opens path (frames.h5) read-only without taking HDF5's file lock, so that a run still being
  // written can be read; only frames whose time attribute exists (written last) are listed.
  explicit RunReader(std::string path);
  const std::string& path() const { return path_; }
  int dimension() const { return dimension_; }  // 2 or 3; 0 when the file does not say
  double l0() const { return l0_; }             // m; 0 when the file does not say
  const std::vector<RunWall>& walls() const { return walls_; }
  const std::vector<double>& times() const { return times_; }  // s, one per complete frame
  int frame_count() const { return static_cast<int>(times_.size()); }
  RunFrame read_frame(int k) const;
  // One per-particle field of frame k as doubles (position and velocity flattened N x 3).
  std::vector<double> read_field(int k, const std::string& name) const;
  // Frame k's wall poses alone (W x 12), empty when absent; for a writer's own process.
  static std::vector<double> wall_pose(const std::string& path, int k);

 private:
  std::string path_;
  int dimension_ = 0;
  double l0_ = 0.0;
  std::vector<RunWall> walls_;
  std::vector<double> times_;
};

}  // namespace slosh::output
