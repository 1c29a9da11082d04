#pragma once
// Generalised winding number (Jacobson, Kavan and Sorkine-Hornung, "Robust inside-outside
// segmentation using generalized winding numbers", SIGGRAPH 2013): the solid angle a triangle mesh
// subtends at p, over 4 pi (in 2D the angle a polyline subtends, over 2 pi). It is 1 inside and 0
// outside a closed mesh, and degrades gracefully across a hole: a small hole changes it near the
// hole only, where ray parity flips every ray that leaves through the hole. Inside means
// |w| >= kWindingInside (the sign follows the orientation, so inside-out meshes work too).
//
// Per triangle, the solid angle is the Van Oosterom and Strackee formula (IEEE Trans. Biomed. Eng.
// 30(2), 1983, eq. 8), with a, b, c the vertices relative to p:
//   tan(Omega / 2) = a . (b x c) / (|a||b||c| + (a . b)|c| + (b . c)|a| + (c . a)|b|).
// WindingTree sums it over a bounding-sphere tree and replaces a far cluster by its dipole term
// (Barill et al., "Fast winding numbers for soups and clouds", SIGGRAPH 2018, eq. 9, first term):
//   Omega_cluster ~ N . (c - p) / |c - p|^3,  N = sum of the cluster's area vectors, c its
// area-weighted centroid.
#include "geometry/mesh.hpp"

#include <vector>

namespace slosh::geometry {

// Inside when |w| reaches one half: halfway between outside (0) and inside (1).
constexpr double kWindingInside = 0.5;

// Solid angle (sr) of triangle abc seen from p; positive when abc is counter-clockwise seen from p's
// far side (p inside a closed, outward-oriented mesh sees every triangle positive).
double solid_angle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Exact sum over every triangle, O(triangles) per point: the oracle for WindingTree.
double winding_number_exact(const TriangleMesh& mesh, const Vec3& p);

// Sum of the signed angles the segments subtend at p, over 2 pi (2D, the xy-plane).
double winding_number_2d(const Polyline2D& lines, const Vec2& p);

class WindingTree {
 public:
  // A cluster of bounding radius r whose centre is farther than far_ratio r from p takes the dipole
  // term. Measured on UV spheres (tests/geometry/winding_number_test.cpp, [timing]): the worst
  // error is 0.044 at 2, 0.016 at 3 and 0.009 at 4 for 16k triangles; 3 keeps it far from the
  // 1/2 between the threshold and either plateau at little cost.
  explicit WindingTree(const TriangleMesh& mesh, double far_ratio = 3.0);
  double operator()(const Vec3& p) const;
  bool contains(const Vec3& p) const;

 private:
  struct Node {
    Vec3 center;       // m, area-weighted centroid of the cluster's triangles
    double radius;     // m, bounding sphere about center
    Vec3 area_vector;  // m^2, sum of the triangles' area vectors (0.5 (b - a) x (c - a))
    int first, count;  // triangles [first, first + count) in triangles_ (leaves only)
    int left, right;   // child nodes, -1 for a leaf
  };
  int build(std::vector<int>& order, int first, int count, const std::vector<Vec3>& centroids);

  std::vector<std::array<Vec3, 3>> triangles_;  // m, in tree order
  std::vector<Node> nodes_;
  double far_ratio_;
};

}  // namespace slosh::geometry
