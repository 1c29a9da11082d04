#include "geometry/mesh.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::geometry {

Aabb TriangleMesh::bounds() const {
  Aabb box;
  for (const Vec3& v : vertices) box.extend(v);
  return box;
}

Aabb Polyline2D::bounds() const {
  Aabb box;
  for (const Vec2& v : vertices) box.extend(Vec3(v.x(), v.y(), 0.0));
  return box;
}

TriangleMesh make_box(const Vec3& lo, const Vec3& hi) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  // Two counter-clockwise (seen from outside) triangles per face.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  return mesh;
}

Polyline2D make_polygon(const std::vector<Vec2>& vertices, bool closed) {
  Polyline2D lines;
  lines.vertices = vertices;
  lines.is_closed = closed;
  const int n = static_cast<int>(vertices.size());
  for (int i = 0; i + 1 < n; ++i) lines.segments.push_back({i, i + 1});
  if (closed && n >= 3) lines.segments.push_back({n - 1, 0});
  return lines;
}

Polyline2D make_rectangle(const Vec2& lo, const Vec2& hi) {
  return make_polygon({lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())}, true);
}

double signed_area(const std::vector<Vec2>& polygon) {
  double area = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % polygon.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * area;
}

namespace {

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

bool point_in_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross2(a, b, p) >= 0.0 && cross2(b, c, p) >= 0.0 && cross2(c, a, p) >= 0.0;
}

// Ear clipping of a simple counter-clockwise polygon; returns index triples.
std::vector<std::array<int, 3>> triangulate(const std::vector<Vec2>& poly) {
  std::vector<int> remaining(poly.size());
  for (std::size_t i = 0; i < poly.size(); ++i) remaining[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> result;
  std::size_t guard = 0;
  while (remaining.size() > 3 && guard++ < 10 * poly.size() * poly.size()) {
    const std::size_t n = remaining.size();
    bool clipped = false;
    for (std::size_t k = 0; k < n; ++k) {
      const int ia = remaining[(k + n - 1) % n], ib = remaining[k], ic = remaining[(k + 1) % n];
      if (cross2(poly[ia], poly[ib], poly[ic]) <= 0.0) continue;  // reflex vertex
      bool contains_other = false;
      for (int other : remaining)
        if (other != ia && other != ib && other != ic && point_in_triangle(poly[other], poly[ia], poly[ib], poly[ic]))
          contains_other = true;
      if (contains_other) continue;
      result.push_back({ia, ib, ic});
      remaining.erase(remaining.begin() + static_cast<long>(k));
      clipped = true;
      break;
    }
    if (!clipped) throw InputError("prism section is not a simple polygon (self-intersecting?); list its vertices in order around the boundary");
  }
  if (remaining.size() == 3) result.push_back({remaining[0], remaining[1], remaining[2]});
  return result;
}

}  // namespace

TriangleMesh make_prism(const std::vector<Vec2>& section_xz, double y0, double y1) {
  if (section_xz.size() < 3) throw InputError("prism section needs at least 3 vertices");
  std::vector<Vec2> poly = section_xz;
  // In the xz-plane seen from -y, counter-clockwise in (x, z) is what the cap at y0 needs.
  if (signed_area(poly) < 0.0) std::reverse(poly.begin(), poly.end());
  const int n = static_cast<int>(poly.size());
  TriangleMesh mesh;
  for (const Vec2& p : poly) mesh.vertices.emplace_back(p.x(), y0, p.y());
  for (const Vec2& p : poly) mesh.vertices.emplace_back(p.x(), y1, p.y());
  // Outward normals: the y0 cap faces -y, the y1 cap faces +y.
  for (const auto& t : triangulate(poly)) {
    mesh.triangles.push_back({t[0], t[1], t[2]});
    mesh.triangles.push_back({n + t[0], n + t[2], n + t[1]});
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh.triangles.push_back({i, n + i, n + j});
    mesh.triangles.push_back({i, n + j, j});
  }
  return mesh;
}

}  // namespace slosh::geometry
