#pragma once
// Wall shapes as plain arrays. 3D walls are triangle meshes; 2D walls are polylines in the
// xy-plane. Units: metres throughout.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/isolate.hpp"

#include <array>
#include <string>
#include <vector>

namespace slosh::geometry {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

struct Aabb {
  Vec3 min = Vec3::Constant(1e300);
  Vec3 max = Vec3::Constant(-1e300);
  void extend(const Vec3& p) { min = min.cwiseMin(p); max = max.cwiseMax(p); }
  bool is_empty() const { return (min.array() > max.array()).any(); }
  // Corner k in [0, 8): bit a of k picks max (set) or min along axis a.
  Vec3 corner(int k) const { return Vec3((k & 1) ? max.x() : min.x(), (k & 2) ? max.y() : min.y(), (k & 4) ? max.z() : min.z()); }
};

struct TriangleMesh {
  std::vector<Vec3> vertices;                 // m, one per vertex
  std::vector<std::array<int, 3>> triangles;  // vertex indices, counter-clockwise seen from outside
  Aabb bounds() const;
};

struct Polyline2D {
  std::vector<Vec2> vertices;               // m
  std::vector<std::array<int, 2>> segments;  // vertex indices
  bool is_closed = false;                    // a closed polygon encloses the fluid
  Aabb bounds() const;
};

// Axis-aligned box with outward-facing triangles (12 triangles).
TriangleMesh make_box(const Vec3& min, const Vec3& max);
// Closed rectangle as four segments.
Polyline2D make_rectangle(const Vec2& min, const Vec2& max);
// Polygon through the given vertices; closed joins the last vertex to the first.
Polyline2D make_polygon(const std::vector<Vec2>& vertices, bool closed);
// A polygon given in the xz-plane (x, z pairs) extruded along y from y0 to y1, with capped ends.
// This is how the paper's corner tanks are 3D: a 2D section swept across the tank width.
TriangleMesh make_prism(const std::vector<Vec2>& section_xz, double y0, double y1);

// Reads any format assimp knows (STL, OBJ, PLY, OFF, glTF, ...), joins all meshes of the file,
// merges identical vertices (unless join_vertices is false: check-mesh wants to see duplicates)
// and multiplies coordinates by scale. Throws InputError naming the file. assimp runs in a child
// process held to limits (isolate.hpp), so a file it hangs or crashes on is an InputError too.
TriangleMesh load_mesh(const std::string& path, double scale, bool join_vertices = true, const IsolationLimits& limits = {});

// Signed area (m^2) of a closed polygon; positive when counter-clockwise.
double signed_area(const std::vector<Vec2>& polygon);

}  // namespace slosh::geometry
