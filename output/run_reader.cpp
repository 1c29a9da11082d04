// HDF5 stays behind the output files (STYLE.md, point 10): this is the read side for tools.
#include "output/run_reader.hpp"

#include "core/error.hpp"

#include <hdf5.h>

#include <filesystem>
#include <utility>

namespace slosh::output {
namespace {

// HDF5 prints its error stack on every failed call; our messages say what went wrong instead.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// An hid_t closed by the function it was opened for.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&& other) noexcept {
    std::swap(id_, other.id_);
    std::swap(close_, other.close_);
    return *this;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

std::string frame_group(int k) { return fmt::format("/frames/{:06d}", k); }

Handle open_file(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path))
    throw InputError(fmt::format("{}: not found (is this a run folder written by slosh run?)", path));
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // A running slosh holds frames.h5 open for writing; without this the lock refuses every reader.
  H5Pset_file_locking(fapl.get(), false, true);
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  // The same process may hold the file open for writing (slosh run --render); HDF5 then shares
  // that open file, and insists on the writer's locking setting.
  if (!file.ok()) file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok())
    throw InputError(fmt::format("{}: cannot be opened as HDF5 (truncated, damaged or not an HDF5 file); "
                                 "re-run the simulation or point at a complete run folder", path));
  return file;
}

bool exists(hid_t loc, const std::string& name) {
  // H5Lexists fails on a path whose parent is missing; check each level.
  std::string partial;
  std::size_t start = name[0] == '/' ? 1 : 0;
  while (start <= name.size()) {
    const std::size_t end = name.find('/', start);
    partial = name.substr(0, end);
    if (H5Lexists(loc, partial.c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return true;
}

bool read_attribute(hid_t loc, const char* name, hid_t type, void* out) {
  if (H5Aexists(loc, name) <= 0) return false;
  Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  return a.ok() && H5Aread(a.get(), type, out) >= 0;
}

std::string read_string_attribute(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) <= 0) return {};
  Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return {};
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    char* s = nullptr;
    if (H5Aread(a.get(), mem.get(), &s) < 0 || s == nullptr) return {};
    std::string out(s);
    H5free_memory(s);
    return out;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), size);
  if (H5Aread(a.get(), mem.get(), out.data()) < 0) return {};
  out.resize(out.find('\0') == std::string::npos ? out.size() : out.find('\0'));
  return out;
}

// A dataset as rows x cols of T (memory type mem); cols = 1 for a 1-D set. Fails with the name.
template <class T>
std::vector<T> read_dataset(hid_t loc, const std::string& name, hid_t mem, std::size_t cols, const std::string& where,
                            std::size_t* rows_out) {
  if (!exists(loc, name)) throw InputError(fmt::format("{}: has no dataset {}", where, name));
  Handle set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.ok()) throw InputError(fmt::format("{}: dataset {} cannot be opened (damaged file?)", where, name));
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 1};
  if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0)
    throw InputError(fmt::format("{}: dataset {} has rank {} (expected 1 or 2)", where, name, rank));
  const std::size_t rows = dims[0], have_cols = rank == 2 ? dims[1] : 1;
  if (have_cols != cols)
    throw InputError(fmt::format("{}: dataset {} has {} columns (expected {})", where, name, have_cols, cols));
  std::vector<T> data(rows * cols);
  if (!data.empty() && H5Dread(set.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw InputError(fmt::format("{}: dataset {} cannot be read (truncated or damaged file); re-run the simulation", where, name));
  if (rows_out) *rows_out = rows;
  return data;
}

}  // namespace

RunReader::RunReader(std::string path) : path_(std::move(path)) {
  QuietErrors quiet;
  Handle file = open_file(path_);
  const hid_t f = file.get();
  int dimension = 0;
  if (read_attribute(f, "dimension", H5T_NATIVE_INT, &dimension)) dimension_ = dimension;
  double l0 = 0.0;
  if (read_attribute(f, "l0", H5T_NATIVE_DOUBLE, &l0)) l0_ = l0;
  if (dimension_ != 0 && dimension_ != 2 && dimension_ != 3)
    throw InputError(fmt::format("{}: attribute dimension is {} (expected 2 or 3)", path_, dimension_));

  for (int w = 0;; ++w) {
    const std::string g = fmt::format("/walls/{:02d}", w);
    if (!exists(f, g)) break;
    Handle group(H5Gopen2(f, g.c_str(), H5P_DEFAULT), H5Gclose);
    RunWall wall;
    wall.name = read_string_attribute(group.get(), "name");
    std::uint8_t closed = 0;
    read_attribute(group.get(), "closed", H5T_NATIVE_UINT8, &closed);
    wall.is_closed = closed != 0;
    const std::string where = fmt::format("{}: wall {}", path_, g);
    std::size_t v = 0;
    wall.vertices = read_dataset<double>(group.get(), "vertices", H5T_NATIVE_DOUBLE, 3, where, &v);
    // Faces are F x 3 (triangles) or F x 2 (segments): try the 3D layout first.
    Handle set(H5Dopen2(group.get(), "faces", H5P_DEFAULT), H5Dclose);
    if (!set.ok()) throw InputError(fmt::format("{}: has no dataset faces", where));
    Handle space(H5Dget_space(set.get()), H5Sclose);
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space.get()) != 2) throw InputError(fmt::format("{}: dataset faces must be F x 3 or F x 2", where));
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    wall.face_size = static_cast<int>(dims[1]);
    if (wall.face_size != 2 && wall.face_size != 3) throw InputError(fmt::format("{}: dataset faces must be F x 3 or F x 2", where));
    wall.faces = read_dataset<int>(group.get(), "faces", H5T_NATIVE_INT, dims[1], where, nullptr);
    for (int index : wall.faces)
      if (index < 0 || static_cast<std::size_t>(index) >= v)
        throw InputError(fmt::format("{}: face index {} is outside its {} vertices", where, index, v));
    walls_.push_back(std::move(wall));
  }

  for (int k = 0;; ++k) {
    const std::string g = frame_group(k);
    if (!exists(f, g)) break;
    Handle group(H5Gopen2(f, g.c_str(), H5P_DEFAULT), H5Gclose);
    double t = 0.0;
    // The writer sets time after the datasets: a frame without it is still being written.
    if (!group.ok() || !read_attribute(group.get(), "time", H5T_NATIVE_DOUBLE, &t)) break;
    times_.push_back(t);
  }
  if (times_.empty())
    throw InputError(fmt::format("{}: holds no complete frame (did the run start? re-run it or wait for its first frame)", path_));
}

RunFrame RunReader::read_frame(int k) const {
  if (k < 0 || k >= frame_count())
    throw InputError(fmt::format("{}: has no frame {} (it has {})", path_, k, frame_count()));
  QuietErrors quiet;
  Handle file = open_file(path_);
  const std::string g = frame_group(k);
  const std::string where = fmt::format("{}: frame {} ({})", path_, k, g);
  if (!exists(file.get(), g)) throw InputError(fmt::format("{}: is missing (was the file replaced?)", where));
  Handle group(H5Gopen2(file.get(), g.c_str(), H5P_DEFAULT), H5Gclose);
  RunFrame out;
  Frame& p = out.particles;
  p.time = times_[static_cast<std::size_t>(k)];
  std::size_t n = 0, m = 0;
  p.position = read_dataset<double>(group.get(), "position", H5T_NATIVE_DOUBLE, 3, where, &n);
  p.velocity = read_dataset<double>(group.get(), "velocity", H5T_NATIVE_DOUBLE, 3, where, &m);
  auto same = [&](const char* name, std::size_t rows) {
    if (rows != n) throw InputError(fmt::format("{}: dataset {} has {} rows but position has {}", where, name, rows, n));
  };
  same("velocity", m);
  p.pressure = read_dataset<double>(group.get(), "pressure", H5T_NATIVE_DOUBLE, 1, where, &m);
  same("pressure", m);
  p.type = read_dataset<std::uint8_t>(group.get(), "type", H5T_NATIVE_UINT8, 1, where, &m);
  same("type", m);
  p.free_surface = read_dataset<std::uint8_t>(group.get(), "free_surface", H5T_NATIVE_UINT8, 1, where, &m);
  same("free_surface", m);
  if (exists(group.get(), "wall_pose")) {
    out.wall_pose = read_dataset<double>(group.get(), "wall_pose", H5T_NATIVE_DOUBLE, 12, where, &m);
    if (!walls_.empty() && m != walls_.size())
      throw InputError(fmt::format("{}: wall_pose has {} rows but the run has {} walls", where, m, walls_.size()));
  }
  return out;
}

std::vector<double> RunReader::wall_pose(const std::string& path, int k) {
  QuietErrors quiet;
  Handle file = open_file(path);
  const std::string name = frame_group(k) + "/wall_pose";
  if (!exists(file.get(), name)) return {};
  return read_dataset<double>(file.get(), name, H5T_NATIVE_DOUBLE, 12, fmt::format("{}: frame {}", path, k), nullptr);
}

std::vector<double> RunReader::read_field(int k, const std::string& name) const {
  if (k < 0 || k >= frame_count())
    throw InputError(fmt::format("{}: has no frame {} (it has {})", path_, k, frame_count()));
  QuietErrors quiet;
  Handle file = open_file(path_);
  const std::string g = frame_group(k);
  const std::string where = fmt::format("{}: frame {} ({})", path_, k, g);
  const std::size_t cols = (name == "position" || name == "velocity") ? 3 : 1;
  return read_dataset<double>(file.get(), g + "/" + name, H5T_NATIVE_DOUBLE, cols, where, nullptr);
}

}  // namespace slosh::output
