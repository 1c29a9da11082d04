#pragma once
// Health checks of a CAD tank mesh before a run: topology, orientation, volume, units, fill, and
// the spots the wall models find hard at a given l0. The same checks back `slosh check-mesh` and
// the refusal of an unusable tank by `slosh run`.
#include "geometry/mesh.hpp"

#include <limits>
#include <string>
#include <vector>

namespace slosh::geometry {

struct MeshCheckOptions {
  double l0 = 0.0;            // m, particle spacing for the hard-spot and particle-count checks (0: skip)
  double re_ratio = 2.1;      // re / l0
  double fill_height = std::numeric_limits<double>::quiet_NaN();  // m along z (after scaling); NaN: none (a mesh may lie below z = 0)
  double fill_ratio = -1.0;   // fraction of the mesh's height; < 0: none
  // The fill of an open mesh is counted on a lattice of this many cells along the largest extent:
  // 40^3 = 64 000 winding-number queries at most, a fraction of a second on 20k triangles, and the
  // volume good to about one cell layer over the wetted surface.
  int open_fill_cells = 40;
  // An open wall (a baffle or plate, closed = false in a scene): its boundary edges are its rim,
  // and it encloses nothing, so holes, orientation and volume are no defects (notes instead);
  // non-manifold edges stay a warning (G-StoP takes closest points on any surface).
  bool open_wall = false;
};

enum class Verdict { usable = 0, warnings = 1, unusable = 2 };

struct MeshFinding {
  Verdict severity;
  std::string what;    // one line: what is wrong
  std::string action;  // one line: what to do about it
};

struct MeshReport {
  std::size_t vertices = 0, triangles = 0, components = 0;
  std::size_t overlapping_parts = 0;     // pairs of parts whose boxes overlap, neither holding the other
  std::size_t duplicate_vertices = 0;    // vertices at the position of an earlier one (welded)
  std::size_t degenerate_triangles = 0;  // zero area or a repeated vertex
  std::size_t boundary_edges = 0, open_loops = 0, non_manifold_edges = 0;
  std::size_t inconsistent_edges = 0;    // interior edges whose two triangles disagree on orientation
  double signed_volume = 0.0;            // m^3 (> 0: normals point out of the enclosed volume)
  Aabb bounds;
  std::string units_guess;               // "metres", "millimetres", ...
  double suggested_scale = 1.0;
  double fill_height = -1.0, fluid_volume = -1.0;  // m, m^3
  double particles_estimate = -1.0;                // fluid volume / l0^d
  bool fill_estimated = false;  // open mesh: fluid_volume counted on a lattice by winding number
  std::size_t sharp_concave_edges = 0;   // interior dihedral angle below 60 degrees
  std::size_t narrow_gaps = 0;           // triangles facing another surface closer than re
  std::size_t large_triangles = 0, small_triangles = 0;
  std::vector<MeshFinding> findings;
  Verdict verdict = Verdict::usable;
  double seconds = 0.0;  // time the check took
};

// Welds vertices closer than weld_tolerance (m), then analyses.
MeshReport check_mesh(const TriangleMesh& mesh, const MeshCheckOptions& options, bool is_indexed_format);

// Where check_mesh's topology findings lie (after the same weld), for drawing them.
struct MeshProblems {
  std::vector<std::array<Vec3, 2>> boundary_edges, non_manifold_edges, inconsistent_edges;  // m, end points
  std::vector<Vec3> degenerate_triangles;  // m, centroids
};
MeshProblems find_problems(const TriangleMesh& mesh);

struct RepairLog {
  std::size_t welded = 0, dropped_degenerate = 0, flipped_for_consistency = 0;
  bool flipped_outward = false;
};

// Safe repairs: weld duplicates, drop degenerate triangles, make orientation consistent within each
// part, flip parts whose normals point inwards. Never closes holes or removes non-manifold parts.
TriangleMesh repair_mesh(const TriangleMesh& mesh, RepairLog& log);

// Binary STL writer (the repaired mesh).
void write_stl(const TriangleMesh& mesh, const std::string& path);

// Volume (m^3) of the part of a closed, outward-oriented mesh below the plane z = height.
double volume_below(const TriangleMesh& mesh, double height);

}  // namespace slosh::geometry
