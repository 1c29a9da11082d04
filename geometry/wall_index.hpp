#pragma once
// Closest-point, crossing and inside queries on one wall, in the wall's own (body) frame.
// 3D walls are triangle meshes searched with Embree's BVH (rtcPointQuery); 2D walls are segment
// lists. Distances are exact in double precision: Embree's float BVH only culls, with the query
// radius rounded up so that nothing within the radius is culled.
#include "geometry/mesh.hpp"

#include <memory>
#include <span>

namespace slosh::geometry {

struct WallCandidate {
  Vec3 point;        // m, closest point on the primitive (face, edge or vertex)
  Vec3 face_normal;  // unit normal of the primitive's plane, oriented towards the query point
  double distance;   // m, |point - query|
  int primitive;     // triangle or segment index
};

// Primitives a query may pass over without computing their closest point: those a caller would
// reject as part of a wall plane it already holds, the contact at distance `distance` along the
// unit vector `unit` from the query point, whose primitive has the oriented face normal
// `face_normal`. A primitive is passed over when its face normal, oriented towards the query point,
// lies within the angle whose cosine is cos_same of face_normal, or when all its vertices lie on or
// behind the plane through the contact point normal to unit (then so does its closest point).
struct KnownWall {
  Vec3 unit;
  double distance;    // m
  Vec3 face_normal;
  double cos_same;
  double tolerance;   // m, "on the plane"
};

class WallIndex {
 public:
  virtual ~WallIndex() = default;
  // Every primitive whose closest point lies within radius of p, nearest first. Writes at most
  // out.size() candidates (the nearest ones) and returns how many it wrote. With skip, the
  // primitives it describes are left out.
  virtual int query_within(const Vec3& p, double radius, std::span<WallCandidate> out, const KnownWall* skip = nullptr) const = 0;
  // The closest point to p on one primitive, as query_within reports it (no radius): for a caller
  // that knows a particle's nearest primitive from an earlier query and asks again after a small move.
  virtual WallCandidate closest_on(int primitive, const Vec3& p) const = 0;
  // First crossing of the segment p -> q with the wall: the parameter t in [0, 1] and the face
  // normal oriented towards p. Returns false when the segment does not cross.
  virtual bool first_crossing(const Vec3& p, const Vec3& q, double& t, Vec3& face_normal) const = 0;
  // Inside test. A watertight mesh: ray parity, three rays with a vote (exact, one Embree ray
  // cast each). A mesh with boundary or non-manifold edges (a CAD tank with small holes): the
  // generalised winding number, |w| >= 1/2 (geometry/winding_number.hpp), which a hole changes
  // only near the hole while parity fails on every ray that leaves through it. 2D: crossing number
  // of a closed polygon.
  virtual bool contains(const Vec3& p) const = 0;
  virtual Aabb bounds() const = 0;
  virtual std::size_t primitive_count() const = 0;
};

// How contains() decides for a triangle mesh: automatic picks ray parity for a watertight mesh and
// the winding number otherwise; the other two force one (tests compare them).
enum class InsideTest { automatic, ray_parity, winding_number };

// Builds the BVH once (about 4 ms for an 18k-triangle glass). Throws InputError on an empty mesh.
std::unique_ptr<WallIndex> make_triangle_index(TriangleMesh mesh, InsideTest inside = InsideTest::automatic);
std::unique_ptr<WallIndex> make_segment_index(Polyline2D lines);

}  // namespace slosh::geometry
