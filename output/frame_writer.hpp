#pragma once
// The run folder's files (README.md, "Run folder"):
//   frames.h5    /frames/NNNNNN/{position (N x 3), velocity (N x 3), pressure (N), type (N),
//                free_surface (N)}, attribute time (s); /point_index (0..N-1, the particles' vertex
//                cells for frames.xdmf; a frame of another count has its own); the file is flushed after every frame, so a
//                run stopped at any moment leaves every finished frame readable;
//   frames.xdmf  a ParaView time series over frames.h5, rewritten (atomically) after every frame:
//                per frame a collection of the particles (Polyvertex) and every wall (Triangle,
//                or Polyline in 2D) where it stands at that frame;
//                /walls/NN/{vertices (V x 3, body frame), faces (F x 3 triangles or F x 2 segments)},
//                attributes name, closed; root attributes dimension, l0; per frame wall_pose (W x 12:
//                R row-major, then t; x_world = R x_body + t), so a run folder renders on its own;
//                a frame whose wall is away from its rest pose also holds that wall's vertices in
//                the world frame, /frames/NNNNNN/wall_vertices/NN (V x 3), for frames.xdmf;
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
  std::vector<double> wall_pose;     // W x 12: R (row-major), t; empty: no walls written
};

struct WallGeometry {
  std::string name;
  bool closed = true;
  int face_size = 3;             // 3: triangles; 2: segments (2D)
  std::vector<double> vertices;  // m, V x 3, body frame (the wall at rest)
  std::vector<int> faces;        // F x face_size
};

class FrameWriter {
 public:
  explicit FrameWriter(const std::string& folder);  // creates frames.h5 (truncates)
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  // Once, before the first frame: the run's dimension, spacing and wall geometry.
  void write_header(int dimension, double l0, const std::vector<WallGeometry>& walls);
  // Throws OutputError when the frame cannot be written; frames.xdmf then still lists exactly
  // the complete frames, and every later write throws at once.
  void write(const Frame& frame);
  int frames_written() const { return frames_; }

 private:
  void write_frame(const Frame& frame);
  void write_header_data(int dimension, double l0, const std::vector<WallGeometry>& walls);
  void place_walls(long long group, const std::vector<double>& pose, std::vector<std::uint8_t>& placed);
  // placed: per wall, whether the frame holds its world-frame vertices; own_index: whether the
  // frame holds its own point_index (a count other than the shared one's).
  std::string xdmf_entry(int k, double time, std::size_t n, const std::vector<std::uint8_t>& placed, bool own_index) const;
  void write_xdmf() const;
  bool failed_ = false;
  std::string folder_;
  long long file_ = -1;  // hid_t
  int frames_ = 0;  // complete frames: in frames.h5 and listed in frames.xdmf
  std::vector<WallGeometry> walls_;                 // the header's, to place moving walls per frame
  std::size_t shared_index_size_ = 0;              // length of /point_index, 0 until written
  std::string entries_;                            // frames.xdmf's frame entries, one per complete frame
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
// The header written by write_header; empty / 0 for runs written before it existed.
std::vector<WallGeometry> read_walls(const std::string& h5_path);
std::vector<double> read_wall_pose(const std::string& h5_path, int frame);
int read_dimension(const std::string& h5_path);
double read_l0(const std::string& h5_path);

}  // namespace slosh::output
