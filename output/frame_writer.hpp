#pragma once
// The run folder's files (README.md, "Run folder"):
//   frames.h5    /frames/NNNNNN/{position (N x 3), velocity (N x 3), pressure (N), type (N),
//                free_surface (N)}, attribute time (s); the file is flushed after every frame, so a
//                run stopped at any moment leaves every finished frame readable;
//   frames.xdmf  a ParaView time series over frames.h5, rewritten (atomically) after every frame;
//   probes.csv   time,NAME1,NAME2,... one row per probe sample, flushed per row.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace slosh::output {

struct Frame {
  double time = 0;                   // s
  std::vector<double> position;      // m, N x 3 row-major (z = 0 in 2D)
  std::vector<double> velocity;      // m/s, N x 3
  std::vector<double> pressure;      // Pa, N
  std::vector<std::uint8_t> type;    // 0 = fluid
  std::vector<std::uint8_t> free_surface;
};

class FrameWriter {
 public:
  explicit FrameWriter(const std::string& folder);  // creates frames.h5 (truncates)
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  void write(const Frame& frame);
  int frames_written() const { return static_cast<int>(times_.size()); }

 private:
  void write_xdmf() const;
  std::string folder_;
  long long file_ = -1;  // hid_t
  std::vector<double> times_;
  std::vector<std::size_t> counts_;
};

class ProbeWriter {
 public:
  ProbeWriter(const std::string& path, const std::vector<std::string>& columns);
  void write(double time, const std::vector<double>& values);

 private:
  std::ofstream out_;
};

// Reads every frame's time and particle count back (for tests and tools).
struct FrameIndex {
  std::vector<double> times;
  std::vector<std::size_t> counts;
};
FrameIndex read_frame_index(const std::string& h5_path);
// Reads one dataset of one frame as doubles (position and velocity flattened N x 3).
std::vector<double> read_frame_dataset(const std::string& h5_path, int frame, const std::string& name);

}  // namespace slosh::output
