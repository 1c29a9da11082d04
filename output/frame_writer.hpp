#pragma once
// The run folder's files (README.md, "Run folder"):
//   frames.h5    /frames/NNNNNN/{position (N x 3), velocity (N x 3), pressure (N), type (N),
//                free_surface (N)}, attribute time (s); /point_index (0..N-1, the particles' vertex
//                cells for frames.xdmf; a frame of another count has its own); the file is flushed after every frame, so a
//                run stopped at any moment leaves every finished frame readable;
//   frames.xdmf  a ParaView time series over frames.h5, rewritten (atomically) as frames come
//                (spaced so that rewriting costs at most a few % of the run; see kIndexRewriteSpacing):
//                per frame a collection of the particles (Polyvertex) and every wall (Triangle,
//                or Polyline in 2D) where it stands at that frame;
//                /walls/NN/{vertices (V x 3, body frame), faces (F x 3 triangles or F x 2 segments)},
//                attributes name, closed; root attributes dimension, l0; per frame wall_pose (W x 12:
//                R row-major, then t; x_world = R x_body + t), so a run folder renders on its own;
//                a frame whose wall is away from its rest pose also holds that wall's vertices in
//                the world frame, /frames/NNNNNN/wall_vertices/NN (V x 3), for frames.xdmf;
//   probes.csv   time,NAME1,NAME2,... one row per probe sample, flushed per row.
#include "core/timer.hpp"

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

// frames.xdmf is rewritten whole (atomically: a reader never sees half an index), so rewriting it
// after every frame made the writing grow as frames squared (3.5 GB over a 2,000-frame run). A
// frame that arrives sooner after the last rewrite than this many times that rewrite's duration
// waits for a later one: rewrites then take at most about 1/20 of the writer's wall time, and the
// index trails the frames by at most about 20 rewrite durations (milliseconds; up to a second for
// an index of 10,000 frames) plus the wall time to the next frame. finish() lists every frame.
inline constexpr double kIndexRewriteSpacing = 20.0;

class FrameWriter {
 public:
  // Creates frames.h5 (truncates). index_spacing: kIndexRewriteSpacing; 0 rewrites frames.xdmf
  // after every frame (tests).
  explicit FrameWriter(const std::string& folder, double index_spacing = kIndexRewriteSpacing);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  // Once, before the first frame: the run's dimension, spacing and wall geometry.
  void write_header(int dimension, double l0, const std::vector<WallGeometry>& walls);
  // Throws OutputError when the frame cannot be written to frames.h5 (the frames before it stay
  // complete), or when it was stored but the index rewrite due after it failed (frames.xdmf then
  // stays as last written and lists only frames_indexed()); every later write throws at once.
  void write(const Frame& frame);
  // Lists every complete frame in frames.xdmf: once the last frame is written (a stopped run's
  // included). Throws OutputError when the index cannot be written (the last one stays); does
  // nothing after an earlier index failure. The destructor does the same, silently, for a run that
  // unwinds past its caller. A writer whose frames.h5 write failed keeps that file open until the
  // process ends (closing it would make HDF5 refuse it as truncated): a process should not reopen
  // that frames.h5 while it runs.
  void finish();
  int frames_written() const { return frames_; }   // complete frames, in frames.h5
  int frames_indexed() const { return listed_; }   // frames in frames.xdmf as it is on disk
  int index_rewrites() const { return rewrites_; }  // how often frames.xdmf was written (tests)

 private:
  void write_frame(const Frame& frame);
  void write_header_data(int dimension, double l0, const std::vector<WallGeometry>& walls);
  void place_walls(long long group, const std::vector<double>& pose, std::vector<std::uint8_t>& placed);
  // placed: per wall, whether the frame holds its world-frame vertices; own_index: whether the
  // frame holds its own point_index (a count other than the shared one's).
  std::string xdmf_entry(int k, double time, std::size_t n, const std::vector<std::uint8_t>& placed, bool own_index) const;
  void write_xdmf() const;
  void update_index();  // frames.xdmf with every complete frame (throws OutputError)
  bool failed_ = false;        // frames.h5 could not take a frame
  bool index_failed_ = false;  // frames.xdmf could not be replaced
  std::string folder_;
  long long file_ = -1;  // hid_t
  int frames_ = 0;  // complete frames: in frames.h5 (and in frames.xdmf once finished, unless its rewrite failed)
  int listed_ = 0;  // frames in frames.xdmf as it is on disk
  int rewrites_ = 0;
  double index_spacing_;
  double last_rewrite_seconds_ = 0.0;  // s, what the last rewrite took
  Stopwatch since_rewrite_;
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
