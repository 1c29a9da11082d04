#include "geometry/winding_number.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace slosh::geometry {
namespace {

// Triangles per leaf: below this a cluster is summed exactly (the dipole test costs as much as a
// few solid angles, so smaller leaves save nothing).
constexpr int kLeafTriangles = 8;

}  // namespace

double solid_angle(const Vec3& p, const Vec3& a_, const Vec3& b_, const Vec3& c_) {
  const Vec3 a = a_ - p, b = b_ - p, c = c_ - p;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = a.dot(b.cross(c));
  const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(numerator, denominator);
}

double winding_number_exact(const TriangleMesh& mesh, const Vec3& p) {
  double sum = 0.0;
  for (const auto& t : mesh.triangles) sum += solid_angle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
  return sum / (4.0 * M_PI);
}

double winding_number_2d(const Polyline2D& lines, const Vec2& p) {
  double sum = 0.0;
  for (const auto& s : lines.segments) {
    const Vec2 a = lines.vertices[s[0]] - p, b = lines.vertices[s[1]] - p;
    sum += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  }
  return sum / (2.0 * M_PI);
}

WindingTree::WindingTree(const TriangleMesh& mesh, double far_ratio) : far_ratio_(far_ratio) {
  std::vector<Vec3> centroids(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tr = mesh.triangles[t];
    centroids[t] = (mesh.vertices[tr[0]] + mesh.vertices[tr[1]] + mesh.vertices[tr[2]]) / 3.0;
  }
  std::vector<int> order(mesh.triangles.size());
  std::iota(order.begin(), order.end(), 0);
  nodes_.reserve(2 * mesh.triangles.size() / kLeafTriangles + 1);
  if (!order.empty()) build(order, 0, static_cast<int>(order.size()), centroids);
  triangles_.reserve(order.size());
  for (int t : order) {
    const auto& tr = mesh.triangles[static_cast<std::size_t>(t)];
    triangles_.push_back({mesh.vertices[tr[0]], mesh.vertices[tr[1]], mesh.vertices[tr[2]]});
  }
  // Cluster moments, from the triangles (now in tree order) of each node.
  for (Node& n : nodes_) {
    Vec3 weighted = Vec3::Zero();
    double area = 0.0;
    n.area_vector = Vec3::Zero();
    for (int k = n.first; k < n.first + n.count; ++k) {
      const auto& v = triangles_[static_cast<std::size_t>(k)];
      const Vec3 av = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]);
      n.area_vector += av;
      area += av.norm();
      weighted += av.norm() * (v[0] + v[1] + v[2]) / 3.0;
    }
    n.center = area > 0.0 ? Vec3(weighted / area) : triangles_[static_cast<std::size_t>(n.first)][0];
    n.radius = 0.0;
    for (int k = n.first; k < n.first + n.count; ++k)
      for (const Vec3& x : triangles_[static_cast<std::size_t>(k)]) n.radius = std::max(n.radius, (x - n.center).norm());
  }
}

// Median split of the centroids along the longest axis of their box.
int WindingTree::build(std::vector<int>& order, int first, int count, const std::vector<Vec3>& centroids) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({Vec3::Zero(), 0.0, Vec3::Zero(), first, count, -1, -1});
  if (count <= kLeafTriangles) return id;
  Aabb box;
  for (int k = first; k < first + count; ++k) box.extend(centroids[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])]);
  int axis = 0;
  (box.max - box.min).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order.begin() + first, order.begin() + first + half, order.begin() + first + count,
                   [&](int a, int b) { return centroids[static_cast<std::size_t>(a)][axis] < centroids[static_cast<std::size_t>(b)][axis]; });
  const int left = build(order, first, half, centroids);
  const int right = build(order, first + half, count - half, centroids);
  nodes_[static_cast<std::size_t>(id)].left = left;
  nodes_[static_cast<std::size_t>(id)].right = right;
  return id;
}

double WindingTree::operator()(const Vec3& p) const {
  if (nodes_.empty()) return 0.0;
  double sum = 0.0;
  int stack[128];  // depth is log2(triangles / kLeafTriangles) + 1: far below 128 for any mesh that fits in memory
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    const Vec3 r = n.center - p;
    const double d = r.norm();
    if (d > far_ratio_ * n.radius) {
      sum += n.area_vector.dot(r) / (d * d * d);
    } else if (n.left < 0) {
      for (int k = n.first; k < n.first + n.count; ++k) {
        const auto& v = triangles_[static_cast<std::size_t>(k)];
        sum += solid_angle(p, v[0], v[1], v[2]);
      }
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return sum / (4.0 * M_PI);
}

bool WindingTree::contains(const Vec3& p) const { return std::abs((*this)(p)) >= kWindingInside; }

}  // namespace slosh::geometry
