#include "geometry/mesh.hpp"
#include "geometry/primitives.hpp"
#include "geometry/wall_index.hpp"

#include "support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <vector>

using namespace slosh::geometry;

namespace {

// An irregular closed mesh: a box with one corner pulled out, so faces, edges and vertices of
// several orientations are each nearest to some query point.
TriangleMesh test_mesh() {
  TriangleMesh m = make_box(Vec3(0, 0, 0), Vec3(0.3, 0.2, 0.1));
  m.vertices[7] += Vec3(0.05, 0.04, 0.03);
  return m;
}

Vec3 brute_force(const TriangleMesh& m, const Vec3& p, double& dist) {
  dist = 1e300;
  Vec3 best;
  for (const auto& t : m.triangles) {
    const Vec3 q = closest_point_on_triangle(p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
    if ((q - p).norm() < dist) { dist = (q - p).norm(); best = q; }
  }
  return best;
}

}  // namespace

TEST_CASE("Embree closest point equals brute force to 1e-9 m at faces, edges and vertices", "[geometry]") {
  const TriangleMesh mesh = test_mesh();
  const auto index = make_triangle_index(mesh);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.45);
  int on_vertex = 0, on_edge = 0, on_face = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 p(u(rng), u(rng) * 0.7, u(rng) * 0.5);
    double dist;
    const Vec3 expected = brute_force(mesh, p, dist);
    WallCandidate c[64];
    const int n = index->query_within(p, dist + 0.01, c);
    REQUIRE(n > 0);
    INFO("query " << p.transpose());
    REQUIRE(c[0].distance == Approx(dist).margin(1e-9));
    REQUIRE((c[0].point - expected).norm() < 1e-9);
    // Which feature is nearest: count the vertices and edges hit, to know the test covers them.
    bool is_vertex = false;
    for (const Vec3& v : mesh.vertices) is_vertex |= (v - expected).norm() < 1e-12;
    int faces_sharing = 0;
    for (int j = 0; j < n; ++j) faces_sharing += (c[j].distance - dist) < 1e-12;
    if (is_vertex) ++on_vertex;
    else if (faces_sharing >= 2) ++on_edge;
    else ++on_face;
  }
  CHECK(on_vertex > 20);
  CHECK(on_edge > 20);
  CHECK(on_face > 20);
}

TEST_CASE("query_within returns every triangle within the radius, nearest first", "[geometry]") {
  const TriangleMesh mesh = test_mesh();
  const auto index = make_triangle_index(mesh);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.3);
  for (int k = 0; k < 500; ++k) {
    const Vec3 p(u(rng), u(rng) * 0.66, u(rng) * 0.33);
    const double radius = 0.05;
    int expected = 0;
    for (const auto& t : mesh.triangles)
      expected += (closest_point_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]) - p).norm() <= radius;
    WallCandidate c[64];
    const int n = index->query_within(p, radius, c);
    REQUIRE(n == expected);
    for (int j = 1; j < n; ++j) REQUIRE(c[j - 1].distance <= c[j].distance);
  }
}

// The query shrinks its radius to the farthest kept candidate once the caller's buffer is full;
// the answer must still be the nearest out.size() triangles, each once, in order, ties by index.
TEST_CASE("a full candidate buffer holds exactly the nearest triangles of a fine sphere", "[geometry]") {
  const TriangleMesh mesh = slosh::test::uv_sphere(0.05, 96, 48);  // 9,216 triangles, edges about 3 mm
  const auto index = make_triangle_index(mesh);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  for (int k = 0; k < 300; ++k) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double radius = 0.02;  // m: hundreds of triangles near the surface
    std::vector<std::pair<double, int>> all;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const double d = (closest_point_on_triangle(p, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]) - p).norm();
      if (d <= radius) all.emplace_back(d, static_cast<int>(t));
    }
    std::sort(all.begin(), all.end());
    WallCandidate c[12];
    const int n = index->query_within(p, radius, c);
    INFO("query " << p.transpose() << " with " << all.size() << " triangles within the radius");
    REQUIRE(n == static_cast<int>(std::min<std::size_t>(all.size(), 12)));
    for (int j = 0; j < n; ++j) {
      REQUIRE(c[j].primitive == all[static_cast<std::size_t>(j)].second);
      REQUIRE(c[j].distance == Approx(all[static_cast<std::size_t>(j)].first).margin(1e-12));
    }
  }
}

TEST_CASE("face normals come back oriented towards the query point", "[geometry]") {
  const auto index = make_triangle_index(make_box(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  WallCandidate c[8];
  REQUIRE(index->query_within(Vec3(0.5, 0.5, 0.02), 0.03, c) >= 1);
  CHECK(c[0].face_normal.z() == Approx(1.0));  // inside the box, above the floor: +z
  REQUIRE(index->query_within(Vec3(0.5, 0.5, -0.02), 0.03, c) >= 1);
  CHECK(c[0].face_normal.z() == Approx(-1.0));
}

TEST_CASE("segment crossings are found exactly in 3D and 2D", "[geometry]") {
  const auto box = make_triangle_index(make_box(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  double t;
  Vec3 n;
  REQUIRE(box->first_crossing(Vec3(0.5, 0.5, 1e-9), Vec3(0.5, 0.5, -1e-9), t, n));
  CHECK(t == Approx(0.5).margin(1e-6));
  CHECK(n.z() == Approx(1.0));  // oriented towards the start, inside
  CHECK_FALSE(box->first_crossing(Vec3(0.5, 0.5, 0.2), Vec3(0.6, 0.4, 0.1), t, n));
  const auto square = make_segment_index(make_rectangle(Vec2(0, 0), Vec2(1, 1)));
  REQUIRE(square->first_crossing(Vec3(0.2, 0.01, 0), Vec3(0.25, -0.01, 0), t, n));
  CHECK(t == Approx(0.5));
  CHECK(n.y() == Approx(1.0));
}

TEST_CASE("inside tests: box, prism with a 30-degree corner, and a 2D polygon", "[geometry]") {
  const auto box = make_triangle_index(make_box(Vec3(0, 0, 0), Vec3(1, 2, 3)));
  CHECK(box->contains(Vec3(0.5, 1.0, 1.5)));
  CHECK_FALSE(box->contains(Vec3(1.5, 1.0, 1.5)));
  const std::vector<Vec2> section = {Vec2(0, 0), Vec2(1.6, 0), Vec2(0.8, 0.46)};
  const TriangleMesh prism = make_prism(section, 0.0, 0.2);
  CHECK(prism.triangles.size() == 8);
  const auto p = make_triangle_index(prism);
  CHECK(p->contains(Vec3(0.8, 0.1, 0.2)));
  CHECK_FALSE(p->contains(Vec3(0.1, 0.1, 0.2)));  // above the 30-degree slope
  const auto poly = make_segment_index(make_polygon(section, true));
  CHECK(poly->contains(Vec3(0.8, 0.2, 0)));
  CHECK_FALSE(poly->contains(Vec3(0.1, 0.2, 0)));
}

TEST_CASE("2D closest point on segments equals brute force", "[geometry]") {
  const std::vector<Vec2> section = {Vec2(0, 0), Vec2(1.6, 0), Vec2(0.8, 0.46)};
  const Polyline2D lines = make_polygon(section, true);
  const auto index = make_segment_index(lines);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.2, 1.8);
  for (int k = 0; k < 1000; ++k) {
    const Vec2 p(u(rng), u(rng) * 0.4);
    double best = 1e300;
    for (const auto& s : lines.segments)
      best = std::min(best, (closest_point_on_segment(p, lines.vertices[s[0]], lines.vertices[s[1]]) - p).norm());
    WallCandidate c[4];
    REQUIRE(index->query_within(Vec3(p.x(), p.y(), 0), best + 1e-3, c) >= 1);
    REQUIRE(c[0].distance == Approx(best).margin(1e-12));
  }
}

TEST_CASE("mesh import: missing, empty and garbage files are clear errors", "[geometry]") {
  CHECK_THROWS_WITH(load_mesh("/nonexistent/tank.stl", 1.0), Catch::Contains("not found"));
  // In the suite's own temporary folder (a fixed /tmp path collided between runs).
  const std::string empty = slosh::test::write_temp("slosh-empty.stl", "");
  CHECK_THROWS_WITH(load_mesh(empty, 1.0), Catch::Contains("empty"));
  const std::string garbage = slosh::test::write_temp("slosh-empty.stl.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n");
  CHECK_THROWS_WITH(load_mesh(garbage, 1.0), Catch::Contains("no triangles") || Catch::Contains("cannot be read"));
}

TEST_CASE("the oracles' closest points are optimal by a test that does not use them", "[geometry]") {
  // The brute-force checks above and in walls_test.cpp use closest_point_on_triangle and
  // closest_point_on_segment, as the indexes do; this checks those two against the definition. q is
  // the nearest point of a convex set T to p exactly when q lies in T and (p - q) . (x - q) <= 0 for
  // every x in T; the left side is linear in x, so T's vertices suffice.
  // Points within [-3, 3]^3, vertices within [-1, 1]^3: the sums below are of terms up to about 10,
  // whose round-off is about 1e-15 each.
  constexpr double kRoundOff = 1e-12;  // m^2: an area or a dot product of such points
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec3 = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  auto area = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z) { return 0.5 * (y - x).cross(z - x).norm(); };
  int face = 0, edge = 0, vertex = 0;  // where the nearest point fell: every region must be met
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d a = vec3(), b = vec3();
    // One triangle in ten a sliver (its third vertex near the line ab).
    const Eigen::Vector3d c = k % 10 ? vec3() : Eigen::Vector3d(a + 0.7 * (b - a) + 1e-3 * vec3());
    const Eigen::Vector3d p = 3.0 * vec3();
    const Eigen::Vector3d q = closest_point_on_triangle(p, a, b, c);
    // In T: in its plane, and the three triangles q makes with the edges fill T's area exactly
    // (outside, they cover more than T).
    const Eigen::Vector3d n = (b - a).cross(c - a);
    REQUIRE(std::abs(n.dot(q - a)) <= kRoundOff * std::max(1.0, n.norm()));
    const double sub[3] = {area(q, b, c), area(a, q, c), area(a, b, q)};
    REQUIRE(sub[0] + sub[1] + sub[2] - area(a, b, c) <= kRoundOff);
    for (const Eigen::Vector3d& x : {a, b, c}) REQUIRE((p - q).dot(x - q) <= kRoundOff);
    const int on_edges = (sub[0] <= kRoundOff) + (sub[1] <= kRoundOff) + (sub[2] <= kRoundOff);
    if ((q - a).norm() == 0.0 || (q - b).norm() == 0.0 || (q - c).norm() == 0.0) ++vertex;
    else if (on_edges > 0) ++edge;
    else ++face;
  }
  CHECK(face > 100);
  CHECK(edge > 100);
  CHECK(vertex > 100);
  // Segments in 2D: q on ab (collinear, between its ends), and optimal against both ends.
  std::uniform_real_distribution<double> u2(-1.0, 1.0);
  int interior = 0, ends = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector2d a(u2(rng), u2(rng)), b(u2(rng), u2(rng)), p(3.0 * u2(rng), 3.0 * u2(rng));
    const Eigen::Vector2d q = closest_point_on_segment(p, a, b), e = b - a, w = q - a;
    REQUIRE(std::abs(e.x() * w.y() - e.y() * w.x()) <= kRoundOff);
    REQUIRE(w.dot(e) >= -kRoundOff);
    REQUIRE(w.dot(e) <= e.squaredNorm() + kRoundOff);
    REQUIRE((p - q).dot(a - q) <= kRoundOff);
    REQUIRE((p - q).dot(b - q) <= kRoundOff);
    if (q == a || q == b) ++ends;
    else ++interior;
  }
  CHECK(interior > 100);
  CHECK(ends > 100);
}
