// HDF5 stays behind this file (STYLE.md, point 10).
#include "output/frame_writer.hpp"

#include "core/error.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace slosh::output {
namespace {

std::string frame_name(int k) { return fmt::format("/frames/{:06d}", k); }

// HDF5's exit handler must never be installed: it would close a file the writer leaves open after
// a failed write (see ~FrameWriter), flushing what the writer avoids. H5dont_atexit works only
// before the library's first call, which a reader in the same process may make before any writer
// exists; a static initialiser of this file comes before main.
[[maybe_unused]] const herr_t kNoExitHandler = H5dont_atexit();

template <class T>
void write_attribute(hid_t object, const char* name, hid_t type, const T& value) {
  const hid_t scalar = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(object, name, type, scalar, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, type, &value);
  H5Aclose(attr);
  H5Sclose(scalar);
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  const hid_t scalar = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(object, name, type, scalar, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, type, value.empty() ? "" : value.c_str());
  H5Aclose(attr);
  H5Sclose(scalar);
  H5Tclose(type);
}

// units: the dataset's "units" attribute (SI, as ParaView and h5dump show it); "1" for flags and
// codes without a unit.
void write_dataset(hid_t group, const char* name, hid_t type, const void* data, hsize_t rows, hsize_t cols, const char* units) {
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  const hid_t set = H5Dcreate2(group, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0 || (rows > 0 && H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)) {
    if (set >= 0) H5Dclose(set);
    H5Sclose(space);
    throw OutputError(fmt::format("cannot write dataset {}", name));
  }
  write_string_attribute(set, "units", units);
  const herr_t closed = H5Dclose(set);
  H5Sclose(space);
  if (closed < 0) throw OutputError(fmt::format("cannot write dataset {}", name));
}


// Reads a whole dataset as T (HDF5 converts the stored type); returns false when it is absent.
template <class T>
bool read_all(hid_t file, const std::string& path, hid_t type, std::vector<T>& out) {
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) return false;
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(set);
  out.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  const herr_t ok = out.empty() ? 0 : H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(space);
  H5Dclose(set);
  return ok >= 0;
}

hid_t open_for_reading(const std::string& h5_path) {
  const hid_t file = H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(fmt::format("{}: cannot be opened as HDF5", h5_path));
  return file;
}

}  // namespace

FrameWriter::FrameWriter(const std::string& folder, double index_spacing) : folder_(folder), index_spacing_(index_spacing) {
  // After a failed write HDF5 1.10 cannot close the file cleanly, and its exit handler then
  // crashed the process closing it again (found with a file-size limit standing in for a full
  // disk): the handler is not installed (this must come before any other HDF5 call; the writer
  // is a run's first), and the file is closed here, by the destructor, when it can be.
  H5dont_atexit();
  // HDF5 prints its whole error stack for every failed call (16 lines for a read-only folder,
  // thousands for a full disk); the writer reports each failure itself, in one line.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fcreate((folder + "/frames.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw InputError(fmt::format("{}/frames.h5: cannot be created (is the folder writable?)", folder));
  const hid_t g = H5Gcreate2(file_, "/frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(g);
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
}

FrameWriter::~FrameWriter() {
  try {
    finish();
  } catch (...) {
    // A destructor cannot report it; a caller that needs to know calls finish() itself.
  }
  // After a failed write the file is not closed: closing flushes a superblock whose end of file
  // counts the space the failed write reserved, and HDF5 then refused the whole file as truncated
  // (a full disk left frames.h5 unreadable). Unclosed, it stays as its last flush left it: every
  // complete frame readable. The handle is the process's to drop (H5dont_atexit above).
  if (file_ >= 0 && !failed_) H5Fclose(file_);
}

void FrameWriter::finish() {
  if (listed_ < frames_ && !index_failed_) update_index();
}

void FrameWriter::update_index() {
  Stopwatch watch;
  try {
    write_xdmf();
  } catch (const OutputError& e) {
    // The frames stay complete (they are in frames.h5, flushed); the index on disk is the last
    // one written, and no further rewrite is tried.
    index_failed_ = true;
    throw OutputError(fmt::format("{}/frames.xdmf could not be written ({}; is the disk full, or a file-size limit reached?): it "
                                  "lists the first {} of the {} complete frames, all of which are in frames.h5",
                                  folder_, e.what(), listed_, frames_));
  }
  listed_ = frames_;
  ++rewrites_;
  // At least 1 ns: a clock that read 0 would make every later frame due.
  last_rewrite_seconds_ = std::max(watch.seconds(), 1e-9);
  since_rewrite_.restart();
}

void FrameWriter::write_header(int dimension, double l0, const std::vector<WallGeometry>& walls) {
  try {
    write_header_data(dimension, l0, walls);
  } catch (const OutputError& e) {
    failed_ = true;
    throw OutputError(fmt::format("{}/frames.h5: its header: {} (is the disk full, or a file-size limit reached?)", folder_, e.what()));
  }
}

void FrameWriter::write_header_data(int dimension, double l0, const std::vector<WallGeometry>& walls) {
  const hid_t root = H5Gopen2(file_, "/", H5P_DEFAULT);
  write_attribute(root, "dimension", H5T_NATIVE_INT, dimension);
  write_attribute(root, "l0", H5T_NATIVE_DOUBLE, l0);
  H5Gclose(root);
  const hid_t group = H5Gcreate2(file_, "/walls", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const WallGeometry& g = walls[w];
    const hid_t wg = H5Gcreate2(group, fmt::format("{:02d}", w).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    write_string_attribute(wg, "name", g.name);
    const std::uint8_t closed = g.closed ? 1 : 0;
    write_attribute(wg, "closed", H5T_NATIVE_UINT8, closed);
    write_dataset(wg, "vertices", H5T_NATIVE_DOUBLE, g.vertices.data(), g.vertices.size() / 3, 3, "m");
    write_dataset(wg, "faces", H5T_NATIVE_INT, g.faces.data(), g.faces.size() / static_cast<std::size_t>(g.face_size),
                  static_cast<hsize_t>(g.face_size), "1");
    H5Gclose(wg);
  }
  H5Gclose(group);
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
  walls_ = walls;
}

void FrameWriter::write(const Frame& f) {
  // After a failed write the file is left as it is: the frames listed in frames.xdmf are the
  // complete ones, and no further HDF5 call is made on a file that could not take the last.
  if (failed_) throw OutputError(fmt::format("{}/frames.h5: an earlier frame could not be written", folder_));
  // A caller's error, not the disk's: checked before anything of the frame is written.
  if (!f.wall_pose.empty() && f.wall_pose.size() != 12 * walls_.size())
    throw OutputError(fmt::format("{}/frames.h5: frame {}: its wall_pose holds {} values, not 12 for each of the header's {} walls",
                                  folder_, frames_written(), f.wall_pose.size(), walls_.size()));
  if (index_failed_) throw OutputError(fmt::format("{}/frames.xdmf: an earlier index could not be written", folder_));
  try {
    write_frame(f);
  } catch (const OutputError& e) {
    failed_ = true;
    throw OutputError(fmt::format("{}/frames.h5: frame {} at t = {:.6g} s: {} (is the disk full, or a file-size limit reached?); "
                                  "the {} frames before it are complete",
                                  folder_, frames_written(), f.time, e.what(), frames_written()));
  }
  if (since_rewrite_.seconds() >= index_spacing_ * last_rewrite_seconds_) update_index();
}

// ParaView cannot apply a pose to a mesh from the XDMF index, so a wall away from its rest pose is
// written in the world frame with the frame (a static wall's pose is the identity, exactly, and
// costs nothing).
void FrameWriter::place_walls(long long group, const std::vector<double>& pose, std::vector<std::uint8_t>& placed) {
  static const double identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  hid_t walls_group = -1;
  std::vector<double> world;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const double* p = &pose[12 * w];
    if (std::equal(p, p + 12, identity)) continue;
    if (walls_group < 0) {
      walls_group = H5Gcreate2(group, "wall_vertices", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (walls_group < 0) throw OutputError("cannot create its wall_vertices group");
    }
    const std::vector<double>& body = walls_[w].vertices;
    world.resize(body.size());
    for (std::size_t v = 0; v + 2 < body.size(); v += 3)
      for (int r = 0; r < 3; ++r) world[v + r] = p[3 * r] * body[v] + p[3 * r + 1] * body[v + 1] + p[3 * r + 2] * body[v + 2] + p[9 + r];
    try {
      write_dataset(walls_group, fmt::format("{:02d}", w).c_str(), H5T_NATIVE_DOUBLE, world.data(), world.size() / 3, 3, "m");
    } catch (const OutputError&) {
      H5Gclose(walls_group);
      throw;
    }
    placed[w] = 1;
  }
  if (walls_group >= 0 && H5Gclose(walls_group) < 0) throw OutputError("cannot close its wall_vertices group");
}

void FrameWriter::write_frame(const Frame& f) {
  const int k = frames_written();
  std::vector<std::uint8_t> placed;
  bool own_index = false;
  const std::size_t n = f.pressure.size();
  const hid_t g = H5Gcreate2(file_, frame_name(k).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) throw OutputError("cannot create its group");
  try {
    write_dataset(g, "position", H5T_NATIVE_DOUBLE, f.position.data(), n, 3, "m");
    write_dataset(g, "velocity", H5T_NATIVE_DOUBLE, f.velocity.data(), n, 3, "m/s");
    write_dataset(g, "pressure", H5T_NATIVE_DOUBLE, f.pressure.data(), n, 1, "Pa");
    write_dataset(g, "type", H5T_NATIVE_UINT8, f.type.data(), n, 1, "1");
    write_dataset(g, "free_surface", H5T_NATIVE_UINT8, f.free_surface.data(), n, 1, "1");
    // Each wall's pose: R row-major (1), then t (m).
    if (!f.wall_pose.empty()) write_dataset(g, "wall_pose", H5T_NATIVE_DOUBLE, f.wall_pose.data(), f.wall_pose.size() / 12, 12, "R: 1, t: m");
    // The particles' vertex cells, 0..N-1: ParaView's Xdmf3 readers make no cell of a Polyvertex
    // topology given without them (the points load, but nothing draws). One index at the root
    // serves every frame of its count; a frame of another count (a particle lost) has its own.
    if (n != shared_index_size_ || n == 0) {
      std::vector<std::int32_t> index(n);
      for (std::size_t i = 0; i < n; ++i) index[i] = static_cast<std::int32_t>(i);
      if (shared_index_size_ == 0 && n > 0) {
        const hid_t root = H5Gopen2(file_, "/", H5P_DEFAULT);
        try {
          write_dataset(root, "point_index", H5T_NATIVE_INT32, index.data(), n, 1, "1");
        } catch (const OutputError&) {
          H5Gclose(root);
          throw;
        }
        H5Gclose(root);
        shared_index_size_ = n;
      } else {
        write_dataset(g, "point_index", H5T_NATIVE_INT32, index.data(), n, 1, "1");
        own_index = true;
      }
    }
    placed.assign(walls_.size(), 0);
    if (!f.wall_pose.empty()) place_walls(g, f.wall_pose, placed);
    write_string_attribute(g, "time_units", "s");
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(g, "time", H5T_NATIVE_DOUBLE, scalar, H5P_DEFAULT, H5P_DEFAULT);
    const bool time_written = attr >= 0 && H5Awrite(attr, H5T_NATIVE_DOUBLE, &f.time) >= 0;
    if (attr >= 0) H5Aclose(attr);
    H5Sclose(scalar);
    if (!time_written) throw OutputError("cannot write its time");
  } catch (const OutputError&) {
    // A group left open would be closed by HDF5's own exit handler after the file, which
    // crashed the process on its way out (found with a file-size limit): close it here.
    H5Gclose(g);
    throw;
  }
  if (H5Gclose(g) < 0 || H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) throw OutputError("cannot flush the file");
  entries_ += xdmf_entry(k, f.time, n, placed, own_index);
  ++frames_;
}

// One frame's entry of frames.xdmf, made once when the frame is written: the index is rewritten
// whole (atomically), and formatting every entry again each time made the output phase grow as
// frames squared (a 2,000-frame run of 200 particles spent 9.7 of its 12.1 s there).
std::string FrameWriter::xdmf_entry(int k, double time, std::size_t n, const std::vector<std::uint8_t>& placed, bool own_index) const {
  const std::string g = "frames.h5:" + frame_name(k);
  std::string x = fmt::format(
      "   <Grid Name=\"frame{0}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n    <Time Value=\"{1:.17g}\"/>\n"
      "    <Grid Name=\"particles\" GridType=\"Uniform\">\n"
      "     <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{2}\" NodesPerElement=\"1\"><DataItem Dimensions=\"{2}\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">{4}</DataItem></Topology>\n"
      "     <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"{2} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{3}/position</DataItem></Geometry>\n",
      k, time, n, g, own_index ? g + "/point_index" : std::string("frames.h5:/point_index"));
  x += fmt::format("     <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\"><DataItem Dimensions=\"{0} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{1}/velocity</DataItem></Attribute>\n", n, g);
  x += fmt::format("     <Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"{0}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{1}/pressure</DataItem></Attribute>\n", n, g);
  for (const char* name : {"type", "free_surface"})
    x += fmt::format("     <Attribute Name=\"{2}\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"{0}\" NumberType=\"UChar\" Precision=\"1\" Format=\"HDF\">{1}/{2}</DataItem></Attribute>\n", n, g, name);
  x += "    </Grid>\n";
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const WallGeometry& wall = walls_[w];
    const std::size_t vertices = wall.vertices.size() / 3, faces = wall.faces.size() / static_cast<std::size_t>(wall.face_size);
    if (faces == 0 || (wall.face_size != 2 && wall.face_size != 3)) continue;
    const std::string where = placed[w] ? fmt::format("{}/wall_vertices/{:02d}", g, w) : fmt::format("frames.h5:/walls/{:02d}/vertices", w);
    const std::string topology = wall.face_size == 3 ? "TopologyType=\"Triangle\"" : "TopologyType=\"Polyline\" NodesPerElement=\"2\"";
    // Wall names are letters, digits, '_' and '-', and not "particles" (scene/scene.cpp).
    x += fmt::format("    <Grid Name=\"{0}\" GridType=\"Uniform\">\n"
                     "     <Topology {1} NumberOfElements=\"{2}\"><DataItem Dimensions=\"{2} {3}\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">frames.h5:/walls/{4:02d}/faces</DataItem></Topology>\n"
                     "     <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"{5} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{6}</DataItem></Geometry>\n"
                     "    </Grid>\n",
                     wall.name, topology, faces, wall.face_size, w, vertices, where);
  }
  x += "   </Grid>\n";
  return x;
}

void FrameWriter::write_xdmf() const {
  const std::string path = folder_ + "/frames.xdmf", tmp = path + ".tmp";
  {
    std::ofstream x(tmp);
    // A temporal collection of spatial collections (what ParaView's own XDMF writer writes for a
    // multiblock time series): each frame holds the particles and the walls as they stood.
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
         "  <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    x << entries_;
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    x.flush();
    if (!x) throw OutputError("cannot write frames.xdmf");  // the old index stays in place
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw OutputError(fmt::format("cannot replace frames.xdmf: {}", ec.message()));
}

ProbeWriter::ProbeWriter(const std::string& path, const std::vector<std::string>& columns) : out_(path) {
  if (!out_) throw InputError(fmt::format("{}: cannot be created", path));
  out_ << "time";
  for (const auto& c : columns) out_ << ',' << c;
  out_ << '\n';
  out_.flush();
}

void ProbeWriter::write(double time, const std::vector<double>& values) {
  out_ << fmt::format("{:.9g}", time);
  for (double v : values) out_ << ',' << fmt::format("{:.9g}", v);
  out_ << '\n';
  out_.flush();
  if (!out_) throw OutputError(fmt::format("probes.csv: the row at t = {:.6g} s could not be written (is the disk full?)", time));
}

FrameIndex read_frame_index(const std::string& h5_path) {
  FrameIndex index;
  const hid_t file = H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(fmt::format("{}: cannot be opened as HDF5", h5_path));
  for (int k = 0;; ++k) {
    const std::string name = frame_name(k);
    if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) break;
    const hid_t g = H5Gopen2(file, name.c_str(), H5P_DEFAULT);
    double t = 0;
    const hid_t attr = H5Aopen(g, "time", H5P_DEFAULT);
    H5Aread(attr, H5T_NATIVE_DOUBLE, &t);
    H5Aclose(attr);
    const hid_t set = H5Dopen2(g, "pressure", H5P_DEFAULT);
    const hid_t space = H5Dget_space(set);
    hsize_t dims[1] = {0};
    H5Sget_simple_extent_dims(space, dims, nullptr);
    H5Sclose(space);
    H5Dclose(set);
    H5Gclose(g);
    index.times.push_back(t);
    index.counts.push_back(static_cast<std::size_t>(dims[0]));
  }
  H5Fclose(file);
  return index;
}

std::vector<double> read_frame_dataset(const std::string& h5_path, int frame, const std::string& name) {
  const hid_t file = H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(fmt::format("{}: cannot be opened as HDF5", h5_path));
  const std::string path = frame_name(frame) + "/" + name;
  if (H5Lexists(file, frame_name(frame).c_str(), H5P_DEFAULT) <= 0 || H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) {
    H5Fclose(file);
    throw InputError(fmt::format("{}: has no dataset {}", h5_path, path));
  }
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(set);
  const hssize_t count = H5Sget_simple_extent_npoints(space);
  std::vector<double> data(static_cast<std::size_t>(count));
  H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Sclose(space);
  H5Dclose(set);
  H5Fclose(file);
  return data;
}

std::vector<WallGeometry> read_walls(const std::string& h5_path) {
  const hid_t file = open_for_reading(h5_path);
  std::vector<WallGeometry> walls;
  for (int w = 0;; ++w) {
    const std::string g = fmt::format("/walls/{:02d}", w);
    if (H5Lexists(file, "/walls", H5P_DEFAULT) <= 0 || H5Lexists(file, g.c_str(), H5P_DEFAULT) <= 0) break;
    WallGeometry geo;
    const hid_t wg = H5Gopen2(file, g.c_str(), H5P_DEFAULT);
    if (H5Aexists(wg, "name") > 0) {
      const hid_t attr = H5Aopen(wg, "name", H5P_DEFAULT);
      const hid_t type = H5Aget_type(attr);
      std::string name(H5Tget_size(type), '\0');
      H5Aread(attr, type, name.data());
      geo.name = name.c_str();
      H5Tclose(type);
      H5Aclose(attr);
    }
    if (H5Aexists(wg, "closed") > 0) {
      std::uint8_t closed = 1;
      const hid_t attr = H5Aopen(wg, "closed", H5P_DEFAULT);
      H5Aread(attr, H5T_NATIVE_UINT8, &closed);
      H5Aclose(attr);
      geo.closed = closed != 0;
    }
    const hid_t set = H5Dopen2(wg, "faces", H5P_DEFAULT);
    const hid_t space = H5Dget_space(set);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
    geo.face_size = rank == 2 ? static_cast<int>(dims[1]) : 1;
    H5Sclose(space);
    H5Dclose(set);
    H5Gclose(wg);
    read_all(file, g + "/vertices", H5T_NATIVE_DOUBLE, geo.vertices);
    read_all(file, g + "/faces", H5T_NATIVE_INT, geo.faces);
    walls.push_back(std::move(geo));
  }
  H5Fclose(file);
  return walls;
}

std::vector<double> read_wall_pose(const std::string& h5_path, int frame) {
  const hid_t file = open_for_reading(h5_path);
  std::vector<double> pose;
  read_all(file, frame_name(frame) + "/wall_pose", H5T_NATIVE_DOUBLE, pose);
  H5Fclose(file);
  return pose;
}

namespace {
template <class T>
T read_root_attribute(const std::string& h5_path, const char* name, hid_t type, T fallback) {
  const hid_t file = open_for_reading(h5_path);
  T value = fallback;
  if (H5Aexists(file, name) > 0) {
    const hid_t attr = H5Aopen(file, name, H5P_DEFAULT);
    H5Aread(attr, type, &value);
    H5Aclose(attr);
  }
  H5Fclose(file);
  return value;
}
}  // namespace

int read_dimension(const std::string& h5_path) { return read_root_attribute<int>(h5_path, "dimension", H5T_NATIVE_INT, 0); }
double read_l0(const std::string& h5_path) { return read_root_attribute<double>(h5_path, "l0", H5T_NATIVE_DOUBLE, 0.0); }

}  // namespace slosh::output
