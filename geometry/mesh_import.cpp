// assimp stays behind this file (STYLE.md, point 10).
#include "core/error.hpp"
#include "geometry/mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <cstdlib>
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
// assimp takes a file for PLY by its extension or by the leading "ply".
void check_ply(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return;  // not PLY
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

}  // namespace

TriangleMesh load_mesh(const std::string& path, double scale, bool join_vertices) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: mesh file not found; check the path (relative paths are taken from the scene file's folder)", path));
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: is a folder, not a mesh file", path));
  if (fs::file_size(path, ec) == 0) throw InputError(fmt::format("{}: mesh file is empty; export the tank again", path));
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError(fmt::format("{}: scale must be a positive number, got {}", path, scale));

  check_ply(path, fs::file_size(path, ec));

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

  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      mesh.vertices.emplace_back(scale * am->mVertices[v].x, scale * am->mVertices[v].y, scale * am->mVertices[v].z);
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.push_back({base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (mesh.triangles.empty())
    throw InputError(fmt::format("{}: contains no triangles (only points or lines?); a wall must be a surface mesh", path));
  for (const Vec3& v : mesh.vertices)
    if (!v.allFinite()) throw InputError(fmt::format("{}: has a vertex with a non-finite coordinate", path));
  return mesh;
}

}  // namespace slosh::geometry
