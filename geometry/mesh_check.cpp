#include "geometry/mesh_check.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/timer.hpp"
#include "geometry/wall_index.hpp"
#include "geometry/winding_number.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <numeric>
#include <unordered_map>

namespace slosh::geometry {
namespace {

// Vertices closer than this fraction of the bounding-box diagonal are the same vertex.
constexpr double kWeldRelative = 1e-9;
// A triangle whose area is below this fraction of the squared diagonal is degenerate.
constexpr double kDegenerateAreaRelative = 1e-14;
// The mirror models fail at concave corners sharper than this (the paper's ERP at 30 and 45 deg).
constexpr double kSharpCornerDeg = 60.0;
// Triangles larger than this many l0, or smaller than 1/this, are reported.
constexpr double kTriangleSizeRatio = 20.0;
// Extents from this size up are taken for millimetres (a 20 m tank in metres is rare next to a
// 20 mm vessel modelled in millimetres); the guess is a warning, never an error.
constexpr double kMillimetreExtent = 20.0;
// Extents below this are no tank (a scale applied twice, or micrometres read as metres): 1 mm
// holds no sloshing a particle method resolves at any l0 a run can afford.
constexpr double kSmallestTankExtent = 1e-3;
// Fewer particles than one 3D neighbourhood (N0 + 1 = 33 at the default re = 2.1 l0; a scene with
// another model.re_ratio has another N0, which slosh run uses) is no continuum: the
// warning slosh run gives (scene/build.cpp).
constexpr double kFewestParticles = 33.0;

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

double diagonal(const TriangleMesh& m) {
  const Aabb b = m.bounds();
  return b.is_empty() ? 0.0 : (b.max - b.min).norm();
}

// Merges vertices within tolerance (hash on a grid of the tolerance; exact duplicates of CAD
// exports land in one cell). Returns the number of vertices merged away.
std::size_t weld(const TriangleMesh& in, TriangleMesh& out) {
  const double tol = std::max(kWeldRelative * diagonal(in), 1e-15);
  std::unordered_map<std::uint64_t, int> cell;
  cell.reserve(in.vertices.size());
  std::vector<int> remap(in.vertices.size());
  out.vertices.clear();
  for (std::size_t v = 0; v < in.vertices.size(); ++v) {
    const Vec3& p = in.vertices[v];
    const auto q = [&](int a) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::llround(p[a] / tol)) & 0x1FFFFF); };
    const std::uint64_t key = q(0) | (q(1) << 21) | (q(2) << 42);
    const auto [it, inserted] = cell.try_emplace(key, static_cast<int>(out.vertices.size()));
    if (inserted) out.vertices.push_back(p);
    remap[v] = it->second;
  }
  out.triangles.resize(in.triangles.size());
  for (std::size_t t = 0; t < in.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) out.triangles[t][k] = remap[in.triangles[t][k]];
  return in.vertices.size() - out.vertices.size();
}

bool is_degenerate(const TriangleMesh& m, const std::array<int, 3>& t, double min_area) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Vec3 n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
  return 0.5 * n.norm() <= min_area;
}

struct HalfEdge {
  std::uint64_t key;  // min vertex << 32 | max vertex
  int triangle;
  bool forward;  // traversed from the smaller vertex index to the larger
};

std::vector<HalfEdge> sorted_edges(const TriangleMesh& m, const std::vector<char>& skip) {
  std::vector<HalfEdge> e;
  e.reserve(3 * m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (skip[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = static_cast<std::uint32_t>(m.triangles[t][k]);
      const std::uint32_t b = static_cast<std::uint32_t>(m.triangles[t][(k + 1) % 3]);
      e.push_back({(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b), static_cast<int>(t), a < b});
    }
  }
  std::sort(e.begin(), e.end(), [](const HalfEdge& x, const HalfEdge& y) { return x.key < y.key || (x.key == y.key && x.triangle < y.triangle); });
  return e;
}

Vec3 face_normal(const TriangleMesh& m, const std::array<int, 3>& t) {
  const Vec3 n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

double signed_volume_of(const TriangleMesh& m, const std::vector<char>& skip) {
  double v = 0.0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    if (!skip[t]) {
      const auto& tr = m.triangles[t];
      v += m.vertices[tr[0]].dot(m.vertices[tr[1]].cross(m.vertices[tr[2]])) / 6.0;
    }
  return v;
}

std::string fmt_m(double x) { return fmt::format("{:.4g}", x); }

}  // namespace

double volume_below(const TriangleMesh& mesh, double height) {
  // Divergence theorem with F = (0, 0, z - H): the cap at z = H contributes nothing, so the volume
  // below H is the integral of (z - H) n_z over the surface clipped to z <= H.
  double volume = 0.0;
  for (const auto& t : mesh.triangles) {
    Vec3 poly[4];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = mesh.vertices[t[k]];
      const Vec3& b = mesh.vertices[t[(k + 1) % 3]];
      const bool a_in = a.z() <= height, b_in = b.z() <= height;
      if (a_in) poly[n++] = a;
      if (a_in != b_in) poly[n++] = a + (height - a.z()) / (b.z() - a.z()) * (b - a);
    }
    for (int k = 1; k + 1 < n; ++k) {
      const Vec3 area = 0.5 * (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
      const double zc = (poly[0].z() + poly[k].z() + poly[k + 1].z()) / 3.0;
      volume += area.z() * (zc - height);
    }
  }
  return volume;  // the floor of an outward mesh: (z - H) < 0 and n_z < 0, a positive volume
}

MeshReport check_mesh(const TriangleMesh& raw, const MeshCheckOptions& o, bool is_indexed_format) {
  Stopwatch watch;
  if (o.open_fill_cells < 1) throw InputError(fmt::format("MeshCheckOptions::open_fill_cells must be at least 1, got {}", o.open_fill_cells));
  MeshReport r;
  TriangleMesh m;
  r.duplicate_vertices = weld(raw, m);
  r.vertices = m.vertices.size();
  r.triangles = m.triangles.size();
  r.bounds = m.bounds();
  const double diag = diagonal(m);
  std::vector<char> degenerate(m.triangles.size(), 0);
  const double min_area = kDegenerateAreaRelative * diag * diag;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) degenerate[t] = is_degenerate(m, m.triangles[t], min_area);
  r.degenerate_triangles = static_cast<std::size_t>(std::count(degenerate.begin(), degenerate.end(), 1));

  // Edges: boundary (1 triangle), manifold (2), non-manifold (> 2); orientation agreement.
  const std::vector<HalfEdge> edges = sorted_edges(m, degenerate);
  UnionFind parts(m.triangles.size());
  UnionFind loops(m.vertices.size());
  std::vector<char> on_boundary(m.vertices.size(), 0);
  std::vector<std::pair<int, int>> manifold_pairs;  // triangle pairs across consistent manifold edges
  std::vector<std::uint64_t> manifold_keys;
  for (std::size_t s = 0; s < edges.size();) {
    std::size_t e = s;
    while (e < edges.size() && edges[e].key == edges[s].key) ++e;
    const std::size_t count = e - s;
    for (std::size_t k = s + 1; k < e; ++k) parts.unite(edges[s].triangle, edges[k].triangle);
    if (count == 1) {
      ++r.boundary_edges;
      const int a = static_cast<int>(edges[s].key >> 32), b = static_cast<int>(edges[s].key & 0xFFFFFFFFu);
      loops.unite(a, b);
      on_boundary[a] = on_boundary[b] = 1;
    } else if (count == 2) {
      if (edges[s].forward == edges[s + 1].forward) ++r.inconsistent_edges;
      else {
        manifold_pairs.emplace_back(edges[s].triangle, edges[s + 1].triangle);
        manifold_keys.push_back(edges[s].key);
      }
    } else {
      ++r.non_manifold_edges;
    }
    s = e;
  }
  {
    std::vector<char> seen(m.vertices.size(), 0);
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      if (on_boundary[v] && !seen[loops.find(static_cast<int>(v))]) { seen[loops.find(static_cast<int>(v))] = 1; ++r.open_loops; }
    std::vector<char> root(m.triangles.size(), 0);
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      if (!degenerate[t] && !root[parts.find(static_cast<int>(t))]) { root[parts.find(static_cast<int>(t))] = 1; ++r.components; }
    // Parts whose boxes overlap without one holding the other may intersect: their volumes (and a
    // fill's) are summed, so the space they share counts twice. A part nested in another's box (a
    // body inside a tank) is not counted: that is how a cavity with a solid in it is modelled.
    if (r.components > 1) {
      std::vector<int> part_of(m.triangles.size(), -1);
      std::vector<Aabb> boxes;
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        if (degenerate[t]) continue;
        int& k = part_of[static_cast<std::size_t>(parts.find(static_cast<int>(t)))];
        if (k < 0) { k = static_cast<int>(boxes.size()); boxes.emplace_back(); }
        for (int v : m.triangles[t]) boxes[static_cast<std::size_t>(k)].extend(m.vertices[static_cast<std::size_t>(v)]);
      }
      auto holds = [](const Aabb& a, const Aabb& b) { return (a.min.array() <= b.min.array()).all() && (b.max.array() <= a.max.array()).all(); };
      for (std::size_t a = 0; a < boxes.size(); ++a)
        for (std::size_t b = a + 1; b < boxes.size(); ++b) {
          const bool touch = (boxes[a].min.array() < boxes[b].max.array()).all() && (boxes[b].min.array() < boxes[a].max.array()).all();
          if (touch && !holds(boxes[a], boxes[b]) && !holds(boxes[b], boxes[a])) ++r.overlapping_parts;
        }
    }
  }
  r.signed_volume = signed_volume_of(m, degenerate);
  const bool closed = r.boundary_edges == 0 && r.non_manifold_edges == 0;
  const bool consistent = r.inconsistent_edges == 0;

  // Units.
  const double extent = r.bounds.is_empty() ? 0.0 : (r.bounds.max - r.bounds.min).maxCoeff();
  if (extent >= kMillimetreExtent) {
    r.units_guess = "millimetres";
    r.suggested_scale = 0.001;
  } else {
    r.units_guess = "metres";
  }

  // Fill.
  const bool fill_asked = !o.open_wall && (std::isfinite(o.fill_height) || o.fill_ratio >= 0.0);  // an open wall holds no fill
  if (closed && consistent && fill_asked) {
    r.fill_height = std::isfinite(o.fill_height) ? o.fill_height : r.bounds.min.z() + o.fill_ratio * (r.bounds.max.z() - r.bounds.min.z());
    const double sign = r.signed_volume < 0 ? -1.0 : 1.0;
    r.fluid_volume = sign * volume_below(m, r.fill_height);
    if (o.l0 > 0.0) r.particles_estimate = r.fluid_volume / (o.l0 * o.l0 * o.l0);
  } else if (!closed && !m.triangles.empty() && fill_asked) {
    // Open (holes, non-manifold edges): no enclosed volume to clip, so count the lattice cells whose
    // centre the winding number puts inside, as the seeding would (geometry/winding_number.hpp).
    r.fill_height = std::isfinite(o.fill_height) ? o.fill_height : r.bounds.min.z() + o.fill_ratio * (r.bounds.max.z() - r.bounds.min.z());
    const Vec3 size = r.bounds.max - r.bounds.min;
    const double h = size.maxCoeff() / o.open_fill_cells;
    if (h > 0.0) {
      const WindingTree tree(m);
      int cells[3];
      for (int a = 0; a < 3; ++a) cells[a] = std::max(1, static_cast<int>(std::ceil(size[a] / h)));
      const std::size_t total = static_cast<std::size_t>(cells[0]) * cells[1] * cells[2];
      const std::size_t inside = parallel_reduce(total, std::size_t{0}, [&](std::size_t i) -> std::size_t {
        const Vec3 p = r.bounds.min + h * Vec3(static_cast<double>(i % cells[0]) + 0.5, static_cast<double>((i / cells[0]) % cells[1]) + 0.5,
                                               static_cast<double>(i / (static_cast<std::size_t>(cells[0]) * cells[1])) + 0.5);
        return p.z() <= r.fill_height && tree.contains(p) ? 1 : 0;
      }, [](std::size_t a, std::size_t b) { return a + b; });
      r.fluid_volume = static_cast<double>(inside) * h * h * h;
      r.fill_estimated = true;
      if (o.l0 > 0.0) r.particles_estimate = r.fluid_volume / (o.l0 * o.l0 * o.l0);
    }
  }

  // Hard spots at l0: sharp concave corners (seen from the enclosed volume), narrow gaps, triangle sizes.
  if (o.l0 > 0.0 && !m.triangles.empty()) {
    const double re = o.re_ratio * o.l0;
    const double outward = r.signed_volume < 0 ? -1.0 : 1.0;
    const double sharp_cos = std::cos((180.0 - kSharpCornerDeg) * M_PI / 180.0);
    for (std::size_t k = 0; k < manifold_pairs.size(); ++k) {
      const auto& t1 = m.triangles[manifold_pairs[k].first];
      const auto& t2 = m.triangles[manifold_pairs[k].second];
      const Vec3 n1 = outward * face_normal(m, t1), n2 = outward * face_normal(m, t2);
      int opposite = t2[0];
      for (int v : t2) if (v != t1[0] && v != t1[1] && v != t1[2]) opposite = v;
      const bool convex_outside = n1.dot(m.vertices[opposite] - m.vertices[t1[0]]) < 0.0;
      if (convex_outside && n1.dot(n2) < sharp_cos) ++r.sharp_concave_edges;  // inside angle below 60 deg
    }
    const auto index = make_triangle_index(m);
    std::vector<std::size_t> narrow(m.triangles.size(), 0);
    parallel_for(m.triangles.size(), [&](std::size_t t) {
      const auto& tr = m.triangles[t];
      if (degenerate[t]) return;
      const Vec3 c = (m.vertices[tr[0]] + m.vertices[tr[1]] + m.vertices[tr[2]]) / 3.0;
      const Vec3 inward = -outward * face_normal(m, tr);
      double tt;
      Vec3 nn;
      const Vec3 start = c + 1e-6 * re * inward;
      if (index->first_crossing(start, start + re * inward, tt, nn)) narrow[t] = 1;
    });
    r.narrow_gaps = static_cast<std::size_t>(std::count(narrow.begin(), narrow.end(), 1));
    for (const auto& tr : m.triangles) {
      double longest = 0;
      for (int k = 0; k < 3; ++k) longest = std::max(longest, (m.vertices[tr[k]] - m.vertices[tr[(k + 1) % 3]]).norm());
      if (longest > kTriangleSizeRatio * o.l0) ++r.large_triangles;
      if (longest < o.l0 / kTriangleSizeRatio) ++r.small_triangles;
    }
  }

  // Findings and verdict.
  auto add = [&](Verdict v, std::string what, std::string action) {
    r.findings.push_back({v, std::move(what), std::move(action)});
    r.verdict = std::max(r.verdict, v);
  };
  if (r.triangles == 0) add(Verdict::unusable, "the mesh has no triangles", "export the tank as a surface mesh");
  if (o.open_wall) {
    if (r.boundary_edges > 0)
      add(Verdict::usable, fmt::format("open wall: {} boundary edges in {} loop(s), its rim", r.boundary_edges, r.open_loops), "nothing to do");
    if (r.non_manifold_edges > 0)
      add(Verdict::warnings, fmt::format("{} non-manifold edges (shared by more than two triangles)", r.non_manifold_edges),
          "check that the wall's sheets are meant to meet there");
  } else if (r.boundary_edges > 0)
    add(Verdict::unusable, fmt::format("not watertight: {} boundary edges in {} open loop(s)", r.boundary_edges, r.open_loops),
        "close the holes in the CAD tool (a tank must enclose its fluid); an open baffle belongs in a wall with closed = false");
  if (r.non_manifold_edges > 0 && !o.open_wall)
    add(Verdict::unusable, fmt::format("{} non-manifold edges (shared by more than two triangles)", r.non_manifold_edges),
        "separate the touching bodies or merge them into one closed shell");
  if (r.inconsistent_edges > 0 && !o.open_wall)
    add(Verdict::warnings, fmt::format("inconsistent orientation across {} edges (flipped triangles)", r.inconsistent_edges),
        "run check-mesh --repair OUT to orient every part consistently");
  if (closed && consistent && r.signed_volume < 0 && !o.open_wall)
    add(Verdict::warnings, "normals point into the enclosed volume (inside-out)", "run check-mesh --repair OUT to flip them outward");
  if (r.duplicate_vertices > 0 && is_indexed_format)
    add(Verdict::warnings, fmt::format("{} duplicate vertices (same position, separate index)", r.duplicate_vertices),
        "run check-mesh --repair OUT to weld them");
  if (r.degenerate_triangles > 0)
    add(Verdict::warnings, fmt::format("{} degenerate triangles (zero area)", r.degenerate_triangles), "run check-mesh --repair OUT to drop them");
  if (extent > 0.0 && extent < kSmallestTankExtent)
    add(Verdict::warnings, fmt::format("largest extent is {} m: smaller than any tank", fmt_m(extent)),
        "check --scale (and the scene's scale): a scale applied twice, or a model in other units");
  if (r.units_guess == "millimetres")
    add(Verdict::warnings, fmt::format("largest extent is {}: {} m across, or millimetres?", fmt_m(extent), fmt_m(extent)),
        "if the model is in millimetres, use --scale 0.001 (and scale = 0.001 in the scene)");
  if (r.duplicate_vertices > 0 && !is_indexed_format)
    add(Verdict::usable, fmt::format("the importer's {} face corners welded into {} vertices", r.vertices + r.duplicate_vertices, r.vertices),
        "nothing to do");
  if (r.fill_estimated)
    add(Verdict::usable, fmt::format("fill volume of the open mesh counted on a lattice of {} cells across with the winding-number inside test", o.open_fill_cells),
        "close the holes for the exact volume");
  if (fill_asked && closed && !consistent)
    add(Verdict::warnings, "fill not computed: with flipped triangles the enclosed volume is not defined",
        "run check-mesh --repair OUT, then check the repaired mesh");
  if (fill_asked && r.fluid_volume >= 0.0 && (r.fill_height <= r.bounds.min.z() || r.fill_height > r.bounds.max.z()))
    add(Verdict::warnings,
        fmt::format("fill height {} m lies {} the mesh ({} to {} m along z)", fmt_m(r.fill_height),
                    r.fill_height < r.bounds.min.z() ? "below" : r.fill_height == r.bounds.min.z() ? "at the bottom of" : "above",
                    fmt_m(r.bounds.min.z()), fmt_m(r.bounds.max.z())),
        r.fill_height <= r.bounds.min.z() ? "no fluid: give a height within the mesh" : "the whole enclosed volume is filled: give a height within the mesh");
  // slosh run refuses a region that seeds no particle, and warns below one particle's neighbourhood.
  if (r.particles_estimate >= 0.0 && r.fluid_volume >= 0.0 && r.particles_estimate < 1.0)
    add(Verdict::unusable, fmt::format("the fill holds about {:.2g} particles at l0 = {} m: no particle to seed", r.particles_estimate, fmt_m(o.l0)),
        "lower l0 or raise the fill");
  else if (r.particles_estimate >= 1.0 && r.particles_estimate < kFewestParticles)
    add(Verdict::warnings, fmt::format("the fill holds about {:.0f} particles at l0 = {} m, fewer than one particle's neighbourhood", r.particles_estimate, fmt_m(o.l0)),
        "lower l0: at this size the pressures and loads say little");
  if (r.components > 1)
    add(Verdict::warnings, fmt::format("{} separate parts", r.components), "check that every part is meant to be a wall");
  if (r.overlapping_parts > 0)
    add(Verdict::warnings, fmt::format("{} pair(s) of parts overlap in their bounding boxes, one not inside the other", r.overlapping_parts),
        "if the parts intersect, the enclosed volume and the fill count their shared space twice: merge them into one closed surface "
        "(a boolean union in the CAD tool)");
  if (r.sharp_concave_edges > 0)
    add(Verdict::warnings, fmt::format("{} edges with an inside angle below {:.0f} degrees", r.sharp_concave_edges, kSharpCornerDeg),
        "mirror walls (erp) fail there; use wall_model = \"gstop\"");
  if (r.narrow_gaps > 0)
    add(Verdict::warnings, fmt::format("{} triangles face another surface closer than re = {} m", r.narrow_gaps, fmt_m(o.re_ratio * o.l0)),
        "the gap holds fewer than two particles across: refine l0 or widen the gap");
  if (r.large_triangles > 0)
    add(Verdict::usable, fmt::format("{} triangles larger than {:.0f} l0", r.large_triangles, kTriangleSizeRatio), "fine for G-StoP (closest points are exact)");
  if (r.small_triangles > 0)
    add(Verdict::usable, fmt::format("{} triangles smaller than l0/{:.0f}", r.small_triangles, kTriangleSizeRatio), "fine, but wall queries cost more; decimate if they dominate");
  r.seconds = watch.seconds();
  return r;
}

MeshProblems find_problems(const TriangleMesh& raw) {
  TriangleMesh m;
  weld(raw, m);
  const double diag = diagonal(m);
  const double min_area = kDegenerateAreaRelative * diag * diag;
  MeshProblems p;
  std::vector<char> degenerate(m.triangles.size(), 0);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tr = m.triangles[t];
    degenerate[t] = is_degenerate(m, tr, min_area);
    if (degenerate[t]) p.degenerate_triangles.push_back((m.vertices[tr[0]] + m.vertices[tr[1]] + m.vertices[tr[2]]) / 3.0);
  }
  const std::vector<HalfEdge> edges = sorted_edges(m, degenerate);
  for (std::size_t s = 0; s < edges.size();) {
    std::size_t e = s;
    while (e < edges.size() && edges[e].key == edges[s].key) ++e;
    const std::array<Vec3, 2> ends = {m.vertices[edges[s].key >> 32], m.vertices[edges[s].key & 0xFFFFFFFFu]};
    if (e - s == 1) p.boundary_edges.push_back(ends);
    else if (e - s == 2 && edges[s].forward == edges[s + 1].forward) p.inconsistent_edges.push_back(ends);
    else if (e - s > 2) p.non_manifold_edges.push_back(ends);
    s = e;
  }
  return p;
}

TriangleMesh repair_mesh(const TriangleMesh& raw, RepairLog& log) {
  TriangleMesh m;
  log.welded = weld(raw, m);
  const double diag = diagonal(m);
  const double min_area = kDegenerateAreaRelative * diag * diag;
  TriangleMesh kept;
  kept.vertices = m.vertices;
  for (const auto& t : m.triangles)
    if (!is_degenerate(m, t, min_area)) kept.triangles.push_back(t);
  log.dropped_degenerate = m.triangles.size() - kept.triangles.size();
  // Orient consistently: walk across edges shared by exactly two triangles, flipping a neighbour
  // that traverses the shared edge in the same direction.
  std::vector<char> none(kept.triangles.size(), 0);
  const std::vector<HalfEdge> edges = sorted_edges(kept, none);
  std::vector<std::vector<int>> adjacent(kept.triangles.size());
  for (std::size_t s = 0; s < edges.size();) {
    std::size_t e = s;
    while (e < edges.size() && edges[e].key == edges[s].key) ++e;
    if (e - s == 2) {
      adjacent[edges[s].triangle].push_back(edges[s + 1].triangle);
      adjacent[edges[s + 1].triangle].push_back(edges[s].triangle);
    }
    s = e;
  }
  auto has_edge_forward = [&](int t, int a, int b) {
    const auto& tr = kept.triangles[t];
    for (int k = 0; k < 3; ++k) if (tr[k] == a && tr[(k + 1) % 3] == b) return true;
    return false;
  };
  std::vector<int> part(kept.triangles.size(), -1);
  int parts = 0;
  for (std::size_t seed = 0; seed < kept.triangles.size(); ++seed) {
    if (part[seed] >= 0) continue;
    std::vector<int> stack = {static_cast<int>(seed)};
    part[seed] = parts;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int u : adjacent[t]) {
        if (part[u] >= 0) continue;
        const auto& tr = kept.triangles[t];
        for (int k = 0; k < 3; ++k) {
          const int a = tr[k], b = tr[(k + 1) % 3];
          if (has_edge_forward(u, a, b)) {  // same direction: u is flipped relative to t
            std::swap(kept.triangles[u][1], kept.triangles[u][2]);
            ++log.flipped_for_consistency;
            break;
          }
        }
        part[u] = parts;
        stack.push_back(u);
      }
    }
    ++parts;
  }
  // Flip parts that enclose negative volume.
  std::vector<double> volume(static_cast<std::size_t>(parts), 0.0);
  for (std::size_t t = 0; t < kept.triangles.size(); ++t) {
    const auto& tr = kept.triangles[t];
    volume[part[t]] += kept.vertices[tr[0]].dot(kept.vertices[tr[1]].cross(kept.vertices[tr[2]])) / 6.0;
  }
  for (std::size_t t = 0; t < kept.triangles.size(); ++t)
    if (volume[part[t]] < 0.0) {
      std::swap(kept.triangles[t][1], kept.triangles[t][2]);
      log.flipped_outward = true;
    }
  return kept;
}

void write_stl(const TriangleMesh& mesh, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(fmt::format("{}: cannot be written", path));
  char header[80] = "slosh repaired mesh";
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : mesh.triangles) {
    const Vec3 nrm = face_normal(mesh, t);
    float data[12];
    for (int k = 0; k < 3; ++k) data[k] = static_cast<float>(nrm[k]);
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) data[3 + 3 * v + k] = static_cast<float>(mesh.vertices[t[v]][k]);
    out.write(reinterpret_cast<const char*>(data), sizeof(data));
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

}  // namespace slosh::geometry
