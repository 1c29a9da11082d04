// assimp stays behind this file (STYLE.md, point 10).
#include "core/error.hpp"
#include "geometry/mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>

namespace slosh::geometry {

TriangleMesh load_mesh(const std::string& path, double scale, bool join_vertices) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: mesh file not found; check the path (relative paths are taken from the scene file's folder)", path));
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: is a folder, not a mesh file", path));
  if (fs::file_size(path, ec) == 0) throw InputError(fmt::format("{}: mesh file is empty; export the tank again", path));
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError(fmt::format("{}: scale must be a positive number, got {}", path, scale));

  Assimp::Importer importer;
  // Keep only triangles; points and lines are dropped so that a file without faces is reported.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_SortByPType | (join_vertices ? static_cast<unsigned>(aiProcess_JoinIdenticalVertices) : 0u));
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
