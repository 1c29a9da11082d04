// assimp stays behind this file (STYLE.md, point 10).
#include "core/error.hpp"
#include "geometry/isolate.hpp"
#include "geometry/mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace slosh::geometry {
namespace {

// assimp 5.2's PLY reader never returns on a header without an "end_header" line (found by
// tests/fuzz; a truncated export is enough), so a file that opens as PLY must have one before
// assimp sees it; and it reserves whatever a count says before reading the rows, so a damaged
// count (an ASCII face list of "333...3" indices, found by tests/fuzz) asked for 7 GB from a
// 300-byte file. Counts are therefore checked against what the file can hold: every element row
// takes at least one byte, and in ASCII every list count at most the tokens left on its line.
// assimp takes a file for PLY by its extension or by a "ply" in its first bytes, and then reads
// it if its first line starts with "ply" in any case ("plY" too, found by tests/fuzz); a first
// line that starts with a line-end byte (\r, \n, \0, \f) is skipped to the next \n first.
// The reader process (isolate.hpp) stops whatever else the check misses; the check stays for its
// clear messages and because it answers at once.
bool starts_as_ply(const std::string& line) {
  return line.size() >= 3 && std::tolower(static_cast<unsigned char>(line[0])) == 'p' &&
         std::tolower(static_cast<unsigned char>(line[1])) == 'l' && std::tolower(static_cast<unsigned char>(line[2])) == 'y';
}

void check_ply(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line)) return;
  const bool leading_line_end = !line.empty() && (line[0] == '\r' || line[0] == '\0' || line[0] == '\f');
  if ((line.empty() || leading_line_end) && !std::getline(in, line)) return;
  if (!starts_as_ply(line)) return;  // not PLY
  struct Element {
    std::string name;
    double count = 0;
    std::vector<bool> is_list;  // per property
  };
  std::vector<Element> elements;
  bool ascii = false, header_done = false;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (first == "end_header") {
      header_done = true;
      break;
    }
    if (first == "format") {
      std::string kind;
      words >> kind;
      ascii = kind == "ascii";
    } else if (first == "element") {
      Element e;
      words >> e.name >> e.count;
      if (!words || !(e.count >= 0) || e.count > static_cast<double>(file_size))
        throw InputError(fmt::format("{}:{}: PLY element \"{}\" declares {} rows, more than a {}-byte file can hold; export the tank again",
                                     path, line_number, e.name, e.count, file_size));
      elements.push_back(e);
    } else if (first == "property" && !elements.empty()) {
      std::string type;
      words >> type;
      elements.back().is_list.push_back(type == "list");
    }
  }
  if (!header_done)
    throw InputError(fmt::format("{}: PLY header has no end_header line (truncated or corrupt header); export the tank again", path));
  if (!ascii) return;
  for (const Element& e : elements)
    for (double row = 0; row < e.count; ++row) {
      if (!std::getline(in, line)) return;  // a short file: assimp reports it
      ++line_number;
      std::istringstream words(line);
      std::vector<std::string> tokens;
      for (std::string t; words >> t;) tokens.push_back(t);
      std::size_t at = 0;
      for (bool list : e.is_list) {
        if (at >= tokens.size()) break;
        if (!list) {
          ++at;
          continue;
        }
        char* end = nullptr;
        const double count = std::strtod(tokens[at].c_str(), &end);
        const double left = static_cast<double>(tokens.size() - at - 1);
        if (end == tokens[at].c_str() || !(count >= 0) || count > left)
          throw InputError(fmt::format("{}:{}: PLY {} list count \"{}\" does not match the {} values on its line; export the tank again",
                                       path, line_number, e.name, tokens[at], left));
        at += 1 + static_cast<std::size_t>(count);
      }
    }
}

// A binary STL is an 80-byte header, a 32-bit triangle count and 50 bytes a triangle; assimp
// takes a file for binary STL only when its size is exactly that, and otherwise says "Failed to
// determine STL storage representation", which tells a user nothing (found by the user-flow
// check: a count that disagrees with the triangles held, or padding after the last one). A file
// with the .stl extension that is not ASCII ("solid" first, no NUL byte in its first kilobyte) is
// checked here, and a mismatch named with its counts.
constexpr std::uintmax_t kStlHeaderBytes = 84, kStlTriangleBytes = 50;
constexpr std::size_t kStlAsciiProbeBytes = 1024;

void check_stl(const std::string& path, std::uintmax_t file_size) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".stl") return;
  std::ifstream in(path, std::ios::binary);
  std::string head(kStlAsciiProbeBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t first = head.find_first_not_of(" \t\r\n");
  const bool ascii = first != std::string::npos && head.compare(first, 5, "solid") == 0 && head.find('\0') == std::string::npos;
  if (ascii) return;
  if (file_size < kStlHeaderBytes)
    throw InputError(fmt::format("{}: {} bytes, too short for a binary STL (80-byte header and a triangle count) and not ASCII STL; "
                                 "export the tank again", path, file_size));
  if (head.size() < kStlHeaderBytes)  // the size says more than could be read
    throw InputError(fmt::format("{}: cannot be read (only {} of its {} bytes); check its permissions", path, head.size(), file_size));
  std::uint32_t count = 0;
  std::memcpy(&count, head.data() + 80, sizeof(count));
  const std::uintmax_t expected = kStlHeaderBytes + kStlTriangleBytes * static_cast<std::uintmax_t>(count);
  if (expected == file_size && count == 0)
    throw InputError(fmt::format("{}: binary STL with no triangles (its header says 0); export the tank again", path));
  if (expected == file_size) return;
  const std::uintmax_t held = (file_size - kStlHeaderBytes) / kStlTriangleBytes;
  const std::uintmax_t extra = (file_size - kStlHeaderBytes) % kStlTriangleBytes;
  if (held == count)
    throw InputError(fmt::format("{}: binary STL with {} bytes after its last triangle (the header's {} triangles end at byte {}); "
                                 "export the tank again, or cut the file to {} bytes", path, extra, count, expected, expected));
  throw InputError(fmt::format("{}: binary STL whose header says {} triangles ({} bytes), but the file has {} bytes ({} whole triangles{}); "
                               "the file is truncated or its count is wrong: export the tank again",
                               path, count, expected, file_size, held, extra ? fmt::format(" and {} bytes more", extra) : std::string()));
}

// Two counts (vertices, triangles) open what the reader process sends back.
constexpr std::size_t kCountBytes = 2 * sizeof(std::uint64_t);

// What runs in the reader process: assimp and our repairs of its structures, nothing else of ours,
// so that tests/fuzz still sees any fault in our own checks in the main process.

std::string read_with_assimp(const std::string& path, bool join_vertices) {
  Assimp::Importer importer;
  // Two passes, because assimp aborts the process on two kinds of malformed file (found by
  // tests/fuzz): ValidateDataStructure turns a face index past the vertex list into an error, and
  // the primitive-type flags, which a reader may set wrongly (a PLY with junk in its face list), are
  // recomputed from the faces before the triangulation, which trusts them and aborts otherwise.
  const aiScene* read = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (read == nullptr)
    throw InputError(fmt::format("{}: cannot be read as a mesh ({}); export it as STL, OBJ or PLY", path, importer.GetErrorString()));
  for (unsigned m = 0; m < read->mNumMeshes; ++m) {
    aiMesh* am = read->mMeshes[m];
    // Empty faces (the PLY reader's leftovers of a damaged face list) are dropped: the
    // triangulation counts them as polygons and aborts.
    unsigned nonempty = 0;
    for (unsigned f = 0; f < am->mNumFaces; ++f) nonempty += am->mFaces[f].mNumIndices > 0 ? 1u : 0u;
    if (nonempty < am->mNumFaces) {
      aiFace* kept = nonempty > 0 ? new aiFace[nonempty] : nullptr;
      unsigned k = 0;
      for (unsigned f = 0; f < am->mNumFaces; ++f) {
        aiFace& face = am->mFaces[f];
        if (face.mNumIndices == 0) continue;
        kept[k].mNumIndices = face.mNumIndices;
        kept[k].mIndices = face.mIndices;  // ownership moves to kept
        face.mIndices = nullptr;
        face.mNumIndices = 0;
        ++k;
      }
      delete[] am->mFaces;
      am->mFaces = kept;
      am->mNumFaces = nonempty;
    }
    unsigned types = 0;
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const unsigned n = am->mFaces[f].mNumIndices;
      types |= n == 1 ? aiPrimitiveType_POINT : n == 2 ? aiPrimitiveType_LINE : n == 3 ? aiPrimitiveType_TRIANGLE : aiPrimitiveType_POLYGON;
    }
    // A mesh left without faces is marked as points, which the sort below removes with the rest.
    am->mPrimitiveTypes = am->mNumFaces > 0 ? types : static_cast<unsigned>(aiPrimitiveType_POINT);
  }
  // Keep only triangles; points and lines are dropped so that a file without faces is reported.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ApplyPostProcessing(
      aiProcess_Triangulate | aiProcess_SortByPType | (join_vertices ? static_cast<unsigned>(aiProcess_JoinIdenticalVertices) : 0u));
  if (scene == nullptr && std::string(importer.GetErrorString()).find("No meshes remaining") != std::string::npos)
    throw InputError(fmt::format("{}: contains no triangles (only points or lines?); a wall must be a surface mesh", path));
  if (scene == nullptr)
    throw InputError(fmt::format("{}: cannot be read as a mesh ({}); export it as STL, OBJ or PLY", path, importer.GetErrorString()));

  // The result goes back as assimp's own arrays, floats and 32-bit indices, half the bytes of our
  // doubles (page faults make bytes dear here); the parent scales them into doubles.
  std::uint64_t nv = 0, nt = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    nv += am->mNumVertices;
    for (unsigned f = 0; f < am->mNumFaces; ++f) nt += am->mFaces[f].mNumIndices == 3 ? 1 : 0;
  }
  if (nv > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    throw InputError(fmt::format("{}: has {} vertices, more than slosh indexes ({}); split the tank mesh", path, nv, std::numeric_limits<int>::max()));
  std::string out;
  out.reserve(kCountBytes + nv * 3 * sizeof(float) + nt * 3 * sizeof(std::int32_t));
  out.append(reinterpret_cast<const char*>(&nv), sizeof nv);
  out.append(reinterpret_cast<const char*>(&nt), sizeof nt);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    static_assert(sizeof(aiVector3D) == 3 * sizeof(float));
    out.append(reinterpret_cast<const char*>(am->mVertices), std::size_t{am->mNumVertices} * sizeof(aiVector3D));
  }
  std::int32_t base = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      const std::int32_t t[3] = {base + static_cast<std::int32_t>(face.mIndices[0]), base + static_cast<std::int32_t>(face.mIndices[1]),
                                 base + static_cast<std::int32_t>(face.mIndices[2])};
      out.append(reinterpret_cast<const char*>(t), sizeof t);
    }
    base += static_cast<std::int32_t>(am->mNumVertices);
  }
  return out;
}

// The reader process's arrays (read_with_assimp) as a mesh in metres.
TriangleMesh from_bytes(const std::string& in, double scale) {
  std::uint64_t nv = 0, nt = 0;
  if (in.size() >= kCountBytes) {
    std::memcpy(&nv, in.data(), sizeof nv);
    std::memcpy(&nt, in.data() + sizeof nv, sizeof nt);
  }
  SLOSH_CHECK_OP(in.size(), ==, kCountBytes + nv * 3 * sizeof(float) + nt * 3 * sizeof(std::int32_t));
  TriangleMesh mesh;
  mesh.vertices.resize(nv);
  mesh.triangles.resize(nt);
  const char* p = in.data() + kCountBytes;
  for (Vec3& v : mesh.vertices) {
    float xyz[3];
    std::memcpy(xyz, p, sizeof xyz);
    p += sizeof xyz;
    v = Vec3(scale * xyz[0], scale * xyz[1], scale * xyz[2]);
  }
  for (auto& t : mesh.triangles) {
    std::int32_t ijk[3];
    std::memcpy(ijk, p, sizeof ijk);
    p += sizeof ijk;
    t = {ijk[0], ijk[1], ijk[2]};
  }
  return mesh;
}

}  // namespace

TriangleMesh load_mesh(const std::string& path, double scale, bool join_vertices, const IsolationLimits& limits) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: mesh file not found; check the path (relative paths are taken from the scene file's folder)", path));
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: is a folder, not a mesh file", path));
  // A device or a pipe (/dev/zero) would be read without end.
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: is not a regular file (a device or a pipe), not a mesh file", path));
  if (fs::file_size(path, ec) == 0) throw InputError(fmt::format("{}: mesh file is empty; export the tank again", path));
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError(fmt::format("{}: scale must be a positive number, got {}", path, scale));

  check_ply(path, fs::file_size(path, ec));
  check_stl(path, fs::file_size(path, ec));

  TriangleMesh mesh;
  try {
    mesh = from_bytes(run_isolated([&] { return read_with_assimp(path, join_vertices); }, limits), scale);
  } catch (const IsolationError& e) {
    throw InputError(fmt::format("{}: the mesh reader (assimp) {} on this file; the file is damaged or uses a feature the reader "
                                 "mishandles: run `slosh check-mesh` on it, or export the tank again, preferably as binary STL",
                                 path, e.what()));
  }
  if (mesh.triangles.empty())
    throw InputError(fmt::format("{}: contains no triangles (only points or lines?); a wall must be a surface mesh", path));
  for (const Vec3& v : mesh.vertices)
    if (!v.allFinite()) throw InputError(fmt::format("{}: has a vertex with a non-finite coordinate", path));
  return mesh;
}

}  // namespace slosh::geometry
