// Embree stays behind this file (STYLE.md, point 10).
#include "geometry/wall_index.hpp"

#include "core/error.hpp"
#include "geometry/primitives.hpp"
#include "geometry/winding_number.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

namespace slosh::geometry {
namespace {

// Embree culls by float bounding boxes; the radius it sees is rounded up by this relative margin
// (well above float's 6e-8) plus an absolute floor, and the exact test is done in double.
constexpr double kEmbreeRadiusMargin = 1e-5;
constexpr double kEmbreeRadiusFloor = 1e-7;  // m

// Keeps the nearest candidates in a caller-provided span, sorted by distance.
// The nearest out.size() candidates, nearest first, ties by primitive index (so the result does not
// depend on the order Embree visits the primitives). Unsorted while collecting, with the farthest
// kept replaced: a query near a finely meshed wall offers hundreds of triangles, and keeping the
// buffer sorted on every offer moved most of it each time.
struct CandidateSink {
  std::span<WallCandidate> out;
  int count = 0;
  int farthest = -1;  // index of the worst kept candidate once the buffer is full
  static bool before(const WallCandidate& a, const WallCandidate& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.primitive < b.primitive;
  }
  // Cheap rejection before the exact distance: a candidate at least this far is not wanted.
  double worst() const {
    return count == static_cast<int>(out.size()) && count > 0 ? out[static_cast<std::size_t>(farthest)].distance
                                                              : std::numeric_limits<double>::infinity();
  }
  void offer(const WallCandidate& c) {
    const int cap = static_cast<int>(out.size());
    if (cap == 0) return;
    if (count < cap) {
      out[static_cast<std::size_t>(count++)] = c;
      if (count == cap) find_farthest();
      return;
    }
    if (!before(c, out[static_cast<std::size_t>(farthest)])) return;
    out[static_cast<std::size_t>(farthest)] = c;
    find_farthest();
  }
  void find_farthest() {
    farthest = 0;
    for (int k = 1; k < count; ++k)
      if (before(out[static_cast<std::size_t>(farthest)], out[static_cast<std::size_t>(k)])) farthest = k;
  }
  int finish() {
    std::sort(out.begin(), out.begin() + count, before);
    return count;
  }
};

// An Embree point query about centre, its radius rounded up so that Embree's single-precision
// culling never drops a primitive the double-precision callback would accept.
RTCPointQuery point_query(const Vec3& centre, double radius) {
  RTCPointQuery query;
  query.x = static_cast<float>(centre.x());
  query.y = static_cast<float>(centre.y());
  query.z = static_cast<float>(centre.z());
  query.time = 0.0f;
  query.radius = static_cast<float>(radius * (1.0 + kEmbreeRadiusMargin) + kEmbreeRadiusFloor);
  return query;
}

Vec3 oriented(const Vec3& normal, const Vec3& point, const Vec3& query) {
  return (query - point).dot(normal) >= 0.0 ? normal : -normal;
}

// KnownWall's test for a primitive with vertices v[0..count) and unit face normal n. The
// orientation needs no closest point: every point of the primitive's plane gives the same sign.
bool is_known_wall(const KnownWall& k, const Vec3& query, const Vec3& n, const Vec3* v, int count) {
  if (oriented(n, v[0], query).dot(k.face_normal) > k.cos_same) return true;
  for (int a = 0; a < count; ++a)
    if ((v[a] - query).dot(k.unit) - k.distance <= -k.tolerance) return false;
  return true;
}

RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (d == nullptr) throw InputError("Embree could not create a device");
    return d;
  }();
  return device;
}

class TriangleIndex final : public WallIndex {
 public:
  TriangleIndex(TriangleMesh mesh, InsideTest inside) : mesh_(std::move(mesh)) {
    if (mesh_.triangles.empty()) throw InputError("wall mesh has no triangles");
    normals_.reserve(mesh_.triangles.size());
    for (const auto& t : mesh_.triangles) {
      const Vec3 n = (mesh_.vertices[t[1]] - mesh_.vertices[t[0]]).cross(mesh_.vertices[t[2]] - mesh_.vertices[t[0]]);
      const double len = n.norm();
      normals_.push_back(len > 0.0 ? Vec3(n / len) : Vec3::Zero());
    }
    scene_ = rtcNewScene(shared_device());
    RTCGeometry geom = rtcNewGeometry(shared_device(), RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), mesh_.vertices.size()));
    for (std::size_t i = 0; i < mesh_.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(mesh_.vertices[i][k]);
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), mesh_.triangles.size()));
    for (std::size_t i = 0; i < mesh_.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(mesh_.triangles[i][k]);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
    // Medium, not high: the high-quality builder splits triangles across leaves (spatial splits),
    // and a point query then meets the same triangle more than once, filling the nearest-first
    // buffer with copies (found on a 9k-triangle sphere; tests/geometry/closest_point_test.cpp).
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
    rtcCommitScene(scene_);
    bounds_ = mesh_.bounds();
    double edges = 0.0;
    for (const auto& t : mesh_.triangles)
      for (int k = 0; k < 3; ++k) edges += (mesh_.vertices[t[(k + 1) % 3]] - mesh_.vertices[t[k]]).norm();
    const double mean_edge = mesh_.triangles.empty() ? 1.0 : edges / (3.0 * static_cast<double>(mesh_.triangles.size()));
    piece_length_ = std::max(kPieceEdges * mean_edge, kMinPieceLength);
    if (inside == InsideTest::winding_number || (inside == InsideTest::automatic && !is_watertight(mesh_)))
      winding_ = std::make_unique<WindingTree>(mesh_);
  }
  ~TriangleIndex() override { rtcReleaseScene(scene_); }
  TriangleIndex(const TriangleIndex&) = delete;
  TriangleIndex& operator=(const TriangleIndex&) = delete;

  int query_within(const Vec3& p, double radius, std::span<WallCandidate> out, const KnownWall* skip) const override {
    struct Context {
      const TriangleIndex* self;
      Vec3 p;
      double radius;
      CandidateSink sink;
      const KnownWall* skip;
    } ctx{this, p, radius, CandidateSink{out}, skip};
    RTCPointQuery query = point_query(p, radius);
    RTCPointQueryContext qctx;
    rtcInitPointQueryContext(&qctx);
    rtcPointQuery(scene_, &query, &qctx, [](RTCPointQueryFunctionArguments* args) -> bool {
      auto* c = static_cast<Context*>(args->userPtr);
      const auto& tri = c->self->mesh_.triangles[args->primID];
      const auto& v = c->self->mesh_.vertices;
      // The distance to the triangle's plane bounds the distance to the triangle from below.
      const double plane = std::abs(c->self->normals_[args->primID].dot(c->p - v[tri[0]]));
      if (plane > c->radius || plane > c->sink.worst()) return false;
      if (c->skip) {
        const Vec3 corners[3] = {v[tri[0]], v[tri[1]], v[tri[2]]};
        if (is_known_wall(*c->skip, c->p, c->self->normals_[args->primID], corners, 3)) return false;
      }
      const Vec3 q = closest_point_on_triangle(c->p, v[tri[0]], v[tri[1]], v[tri[2]]);
      const double d = (q - c->p).norm();
      if (d > c->radius) return false;
      c->sink.offer({q, oriented(c->self->normals_[args->primID], q, c->p), d, static_cast<int>(args->primID)});
      // Once the buffer is full only primitives nearer than its farthest are wanted: shrinking
      // the query to that distance lets Embree skip the rest of the BVH (near a finely meshed
      // wall, most of the hundreds of triangles within the radius).
      const double worst = c->sink.worst();
      if (worst >= c->radius) return false;
      c->radius = worst;
      args->query->radius = point_query(c->p, worst).radius;
      return true;
    }, &ctx);
    return ctx.sink.finish();
  }

  WallCandidate closest_on(int primitive, const Vec3& p) const override {
    const auto& tri = mesh_.triangles[static_cast<std::size_t>(primitive)];
    const auto& v = mesh_.vertices;
    const Vec3 q = closest_point_on_triangle(p, v[tri[0]], v[tri[1]], v[tri[2]]);
    return {q, oriented(normals_[static_cast<std::size_t>(primitive)], q, p), (q - p).norm(), primitive};
  }

  bool first_crossing(const Vec3& p, const Vec3& q, double& t_out, Vec3& normal_out) const override {
    // The segment is walked in pieces no longer than piece_length_; every triangle that meets a
    // piece lies within half the piece's length of its midpoint, so one point query per piece finds
    // them, each tested exactly (double precision) in the callback. A long segment (seeding rays
    // across a whole tank) then visits the triangles along it, not the whole mesh.
    struct Context {
      const TriangleIndex* self;
      Vec3 p, q;
      double best;
      int prim;
    } ctx{this, p, q, 2.0, -1};
    const double length = (q - p).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / piece_length_)));
    for (int k = 0; k < pieces; ++k) {
      const double t0 = static_cast<double>(k) / pieces, t1 = static_cast<double>(k + 1) / pieces;
      const Vec3 mid = p + 0.5 * (t0 + t1) * (q - p);
      const double reach = 0.5 * (t1 - t0) * length;
      RTCPointQuery query = point_query(mid, reach);
      RTCPointQueryContext qctx;
      rtcInitPointQueryContext(&qctx);
      rtcPointQuery(scene_, &query, &qctx, [](RTCPointQueryFunctionArguments* args) -> bool {
        auto* c = static_cast<Context*>(args->userPtr);
        const auto& tri = c->self->mesh_.triangles[args->primID];
        const auto& v = c->self->mesh_.vertices;
        const double t = segment_triangle_crossing(c->p, c->q, v[tri[0]], v[tri[1]], v[tri[2]]);
        const int prim = static_cast<int>(args->primID);
        if (t >= 0.0 && (t < c->best || (t == c->best && prim < c->prim))) {
          c->best = t;
          c->prim = prim;
        }
        return false;
      }, &ctx);
      if (ctx.prim >= 0 && ctx.best <= t1) break;  // no later piece can hold an earlier crossing
    }
    if (ctx.prim < 0) return false;
    t_out = ctx.best;
    normal_out = oriented(normals_[static_cast<std::size_t>(ctx.prim)], p + t_out * (q - p), p);
    return true;
  }

  bool contains(const Vec3& p) const override {
    if (winding_) return winding_->contains(p);
    // Three rays in skew directions; the majority of parities decides (robust to a ray grazing an
    // edge or passing a small hole).
    static const Vec3 dirs[3] = {Vec3(0.5773, 0.5774, 0.5775).normalized(), Vec3(-0.7071, 0.1, 0.6999).normalized(),
                                 Vec3(0.1, -0.8, -0.5916).normalized()};
    int votes = 0;
    for (const Vec3& d : dirs) votes += count_hits(p, d) % 2;
    return votes >= 2;
  }

  Aabb bounds() const override { return bounds_; }
  std::size_t primitive_count() const override { return mesh_.triangles.size(); }

 private:
  // Crossing pieces span this many mean edge lengths: a piece's query sphere then holds a few
  // dozen triangles of a surface through it, and a segment shorter than that is one query.
  static constexpr double kPieceEdges = 4.0;
  static constexpr double kMinPieceLength = 1e-6;  // m: a degenerate mesh must not make pieces vanish
  double piece_length_ = 1.0;  // m

  int count_hits(const Vec3& origin, const Vec3& dir) const {
    int hits = 0;
    float tnear = 0.0f;
    for (int guard = 0; guard < 100000; ++guard) {
      RTCRayHit rh;
      rh.ray.org_x = static_cast<float>(origin.x());
      rh.ray.org_y = static_cast<float>(origin.y());
      rh.ray.org_z = static_cast<float>(origin.z());
      rh.ray.dir_x = static_cast<float>(dir.x());
      rh.ray.dir_y = static_cast<float>(dir.y());
      rh.ray.dir_z = static_cast<float>(dir.z());
      rh.ray.tnear = tnear;
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.flags = 0;
      rh.ray.time = 0.0f;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      RTCIntersectContext ictx;
      rtcInitIntersectContext(&ictx);
      rtcIntersect1(scene_, &ictx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
      ++hits;
      tnear = std::nextafter(rh.ray.tfar, std::numeric_limits<float>::infinity()) * (1.0f + 1e-6f) + 1e-9f;
    }
    return hits;
  }

  // Every edge shared by exactly two triangles, vertices taken by position: STL repeats each
  // vertex per face, and assimp's join keeps them apart because their normals differ.
  static bool is_watertight(const TriangleMesh& m) {
    std::vector<int> by_position(m.vertices.size());
    std::iota(by_position.begin(), by_position.end(), 0);
    const auto less = [&](int a, int b) {
      return std::lexicographical_compare(m.vertices[a].data(), m.vertices[a].data() + 3, m.vertices[b].data(), m.vertices[b].data() + 3);
    };
    std::sort(by_position.begin(), by_position.end(), less);
    std::vector<std::uint32_t> id(m.vertices.size());
    for (std::size_t k = 0; k < by_position.size(); ++k)
      id[by_position[k]] = k > 0 && m.vertices[by_position[k]] == m.vertices[by_position[k - 1]] ? id[by_position[k - 1]]
                                                                                               : static_cast<std::uint32_t>(k);
    std::vector<std::uint64_t> edges;
    edges.reserve(3 * m.triangles.size());
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = id[t[k]], b = id[t[(k + 1) % 3]];
        edges.push_back((std::uint64_t(std::min(a, b)) << 32) | std::max(a, b));
      }
    std::sort(edges.begin(), edges.end());
    for (std::size_t s = 0; s < edges.size();) {
      std::size_t e = s;
      while (e < edges.size() && edges[e] == edges[s]) ++e;
      if (e - s != 2) return false;
      s = e;
    }
    return true;
  }

  TriangleMesh mesh_;
  std::vector<Vec3> normals_;
  RTCScene scene_ = nullptr;
  Aabb bounds_;
  std::unique_ptr<WindingTree> winding_;  // only for a mesh that is not watertight
};

class SegmentIndex final : public WallIndex {
 public:
  explicit SegmentIndex(Polyline2D lines) : lines_(std::move(lines)) {
    if (lines_.segments.empty()) throw InputError("2D wall has no segments (needs at least two vertices)");
    for (const auto& s : lines_.segments) {
      const Vec2 d = lines_.vertices[s[1]] - lines_.vertices[s[0]];
      const double len = d.norm();
      normals_.push_back(len > 0.0 ? Vec2(-d.y() / len, d.x() / len) : Vec2::Zero());
    }
    bounds_ = lines_.bounds();
  }

  int query_within(const Vec3& p3, double radius, std::span<WallCandidate> out, const KnownWall* skip) const override {
    const Vec2 p = p3.head<2>();
    CandidateSink sink{out};
    for (std::size_t k = 0; k < lines_.segments.size(); ++k) {
      const auto& s = lines_.segments[k];
      if (skip) {
        const Vec2 &a = lines_.vertices[s[0]], &b = lines_.vertices[s[1]];
        const Vec3 ends[2] = {Vec3(a.x(), a.y(), 0.0), Vec3(b.x(), b.y(), 0.0)};
        if (is_known_wall(*skip, Vec3(p.x(), p.y(), 0.0), Vec3(normals_[k].x(), normals_[k].y(), 0.0), ends, 2)) continue;
      }
      const Vec2 q = closest_point_on_segment(p, lines_.vertices[s[0]], lines_.vertices[s[1]]);
      const double d = (q - p).norm();
      if (d > radius) continue;
      const Vec3 q3(q.x(), q.y(), 0.0);
      sink.offer({q3, oriented(Vec3(normals_[k].x(), normals_[k].y(), 0.0), q3, Vec3(p.x(), p.y(), 0.0)), d, static_cast<int>(k)});
    }
    return sink.finish();
  }

  WallCandidate closest_on(int primitive, const Vec3& p3) const override {
    const Vec2 p = p3.head<2>();
    const auto& s = lines_.segments[static_cast<std::size_t>(primitive)];
    const Vec2 q = closest_point_on_segment(p, lines_.vertices[s[0]], lines_.vertices[s[1]]);
    const Vec3 q3(q.x(), q.y(), 0.0);
    const Vec2& n = normals_[static_cast<std::size_t>(primitive)];
    return {q3, oriented(Vec3(n.x(), n.y(), 0.0), q3, Vec3(p.x(), p.y(), 0.0)), (q - p).norm(), primitive};
  }

  bool first_crossing(const Vec3& p3, const Vec3& q3, double& t_out, Vec3& normal_out) const override {
    const Vec2 p = p3.head<2>(), q = q3.head<2>();
    bool found = false;
    t_out = 2.0;
    for (std::size_t k = 0; k < lines_.segments.size(); ++k) {
      const auto& s = lines_.segments[k];
      const double t = segment_segment_crossing(p, q, lines_.vertices[s[0]], lines_.vertices[s[1]]);
      if (t >= 0.0 && t < t_out) {
        t_out = t;
        const Vec2 x = p + t * (q - p);
        normal_out = oriented(Vec3(normals_[k].x(), normals_[k].y(), 0.0), Vec3(x.x(), x.y(), 0.0), Vec3(p.x(), p.y(), 0.0));
        found = true;
      }
    }
    return found;
  }

  bool contains(const Vec3& p3) const override {
    if (!lines_.is_closed) return false;
    // Crossing number with a horizontal ray to +x.
    const Vec2 p = p3.head<2>();
    bool inside = false;
    for (const auto& s : lines_.segments) {
      const Vec2& a = lines_.vertices[s[0]];
      const Vec2& b = lines_.vertices[s[1]];
      if ((a.y() > p.y()) != (b.y() > p.y())) {
        const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
        if (x > p.x()) inside = !inside;
      }
    }
    return inside;
  }

  Aabb bounds() const override { return bounds_; }
  std::size_t primitive_count() const override { return lines_.segments.size(); }

 private:
  Polyline2D lines_;
  std::vector<Vec2> normals_;
  Aabb bounds_;
};

}  // namespace

std::unique_ptr<WallIndex> make_triangle_index(TriangleMesh mesh, InsideTest inside) {
  return std::make_unique<TriangleIndex>(std::move(mesh), inside);
}
std::unique_ptr<WallIndex> make_segment_index(Polyline2D lines) { return std::make_unique<SegmentIndex>(std::move(lines)); }

}  // namespace slosh::geometry
