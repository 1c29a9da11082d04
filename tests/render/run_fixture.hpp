#pragma once
// Synthetic run folders for the render tests, written by output::FrameWriter (header with the
// walls, frames with their poses), so that the tests also hold the reader to the writer.
#include "output/frame_writer.hpp"
#include "output/run_reader.hpp"

#include <string>
#include <vector>

namespace slosh::test {

struct SyntheticRun {
  int dimension = 3;
  double l0 = 0.02;
  std::vector<output::Frame> frames;
  std::vector<output::RunWall> walls;
  std::vector<std::vector<double>> wall_poses;  // per frame, W x 12; empty = none written
  bool write_attributes = true;                  // false: a run from before walls were stored
};

// Writes folder/frames.h5 (and a scene.toml with dimension and l0) and returns folder.
std::string write_run(const std::string& folder, const SyntheticRun& run);

output::RunWall box_wall(double x0, double y0, double z0, double x1, double y1, double z1);
output::RunWall rectangle_wall_2d(double x0, double y0, double x1, double y1);  // four segments

}  // namespace slosh::test
