#include "app/check_mesh.hpp"

#include "core/error.hpp"
#include "render/image_io.hpp"
#include "render/mesh_preview.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace slosh::app {
namespace {

const char* verdict_name(geometry::Verdict v) {
  return v == geometry::Verdict::usable ? "usable" : v == geometry::Verdict::warnings ? "usable with warnings" : "not usable";
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

// The colour key of --preview (README, check-mesh).
constexpr render::Rgb kBoundaryColor = {230, 25, 25};      // red
constexpr render::Rgb kNonManifoldColor = {220, 0, 220};   // magenta
constexpr render::Rgb kInconsistentColor = {255, 140, 0};  // orange
constexpr render::Rgb kDegenerateColor = {255, 225, 0};    // yellow
constexpr int kPreviewWidth = 960, kPreviewHeight = 720;   // px

void write_preview(const geometry::TriangleMesh& mesh, const std::string& path) {
  // Fail on a bad path before the (seconds-long) render, with the path in the message.
  const std::filesystem::path out(path);
  const std::filesystem::path folder = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw InputError(fmt::format("--preview {}: folder {} does not exist", path, folder.string()));
  if (std::filesystem::is_directory(out, ec)) throw InputError(fmt::format("--preview {}: is a folder, give a .png file name", path));
  const geometry::MeshProblems problems = geometry::find_problems(mesh);
  output::RunWall wall{"mesh", true, {}, {}, 3};
  for (const auto& v : mesh.vertices) wall.vertices.insert(wall.vertices.end(), {v.x(), v.y(), v.z()});
  for (const auto& t : mesh.triangles) wall.faces.insert(wall.faces.end(), {t[0], t[1], t[2]});
  auto edges = [](const std::string& label, render::Rgb color, const std::vector<std::array<geometry::Vec3, 2>>& list) {
    render::PreviewLayer layer{label, color, {}, {}};
    for (const auto& e : list) layer.segments.insert(layer.segments.end(), {e[0].x(), e[0].y(), e[0].z(), e[1].x(), e[1].y(), e[1].z()});
    return layer;
  };
  std::vector<render::PreviewLayer> layers = {edges("boundary edges", kBoundaryColor, problems.boundary_edges),
                                              edges("non-manifold edges", kNonManifoldColor, problems.non_manifold_edges),
                                              edges("inconsistent edges", kInconsistentColor, problems.inconsistent_edges),
                                              render::PreviewLayer{"degenerate triangles", kDegenerateColor, {}, {}}};
  for (const auto& c : problems.degenerate_triangles) layers.back().points.insert(layers.back().points.end(), {c.x(), c.y(), c.z()});
  render::write_png(path, render::render_mesh_preview(wall, layers, kPreviewWidth, kPreviewHeight));
}

}  // namespace

int check_mesh_command(const CheckMeshFlags& f) {
  // The repaired mesh is written as binary STL whatever the name says: a name that promises
  // another format would mislead whoever opens it.
  if (!f.repair_out.empty()) {
    std::string ext = std::filesystem::path(f.repair_out).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".stl")
      throw InputError(fmt::format("--repair {}: the repaired mesh is written as binary STL; give it a .stl name", f.repair_out));
    // Its folder is checked now, not after the report: a report (--json: with its exit status)
    // followed by a failed write would contradict itself.
    const std::filesystem::path folder = std::filesystem::path(f.repair_out).parent_path();
    if (!folder.empty() && !std::filesystem::is_directory(folder))
      throw InputError(fmt::format("--repair {}: the folder {} does not exist; create it or write elsewhere", f.repair_out, folder.string()));
  }
  const geometry::TriangleMesh mesh = geometry::load_mesh(f.file, f.scale, /*join_vertices=*/false);
  // assimp hands every format over with vertices expanded per face (OBJ included), so a duplicate
  // in the file cannot be told from the importer's expansion: welds are reported as a note.
  const geometry::MeshReport r = geometry::check_mesh(mesh, f.options, /*is_indexed_format=*/false);
  if (!f.preview_out.empty()) write_preview(mesh, f.preview_out);
  if (f.json) {
    std::printf("{\n  \"file\": \"%s\",\n  \"scale\": %.9g,\n  \"vertices\": %zu,\n  \"triangles\": %zu,\n  \"components\": %zu,\n",
                json_escape(f.file).c_str(), f.scale, r.vertices, r.triangles, r.components);
    std::printf("  \"bounds_min\": [%.9g, %.9g, %.9g],\n  \"bounds_max\": [%.9g, %.9g, %.9g],\n", r.bounds.min.x(), r.bounds.min.y(),
                r.bounds.min.z(), r.bounds.max.x(), r.bounds.max.y(), r.bounds.max.z());
    std::printf("  \"units_guess\": \"%s\",\n  \"suggested_scale\": %.9g,\n", r.units_guess.c_str(), r.suggested_scale);
    // Quantities not computed are null (no fill asked, a flipped mesh, no l0 for the particle count),
    // and so is the volume of a surface that encloses none (open, non-manifold or flipped), as the
    // text report's "none" / "not defined".
    auto number_or_null = [](double x, bool known) { return known ? fmt::format("{:.9g}", x) : std::string("null"); };
    const bool encloses = r.boundary_edges == 0 && r.non_manifold_edges == 0 && r.inconsistent_edges == 0;
    std::printf("  \"duplicate_vertices\": %zu,\n  \"degenerate_triangles\": %zu,\n  \"boundary_edges\": %zu,\n  \"open_loops\": %zu,\n"
                "  \"non_manifold_edges\": %zu,\n  \"inconsistent_edges\": %zu,\n  \"overlapping_parts\": %zu,\n  \"signed_volume_m3\": %s,\n",
                r.duplicate_vertices, r.degenerate_triangles, r.boundary_edges, r.open_loops, r.non_manifold_edges,
                r.inconsistent_edges, r.overlapping_parts, number_or_null(r.signed_volume, encloses).c_str());
    const bool filled = r.fluid_volume >= 0.0;
    std::printf("  \"fill_height_m\": %s,\n  \"fluid_volume_m3\": %s,\n  \"fill_estimated\": %s,\n  \"particles_estimate\": %s,\n",
                number_or_null(r.fill_height, filled).c_str(), number_or_null(r.fluid_volume, filled).c_str(), r.fill_estimated ? "true" : "false",
                // a count: whole, as the text report's "about N particles"
                number_or_null(std::round(r.particles_estimate), filled && r.particles_estimate >= 0.0).c_str());
    std::printf("  \"sharp_concave_edges\": %zu,\n  \"narrow_gaps\": %zu,\n  \"large_triangles\": %zu,\n  \"small_triangles\": %zu,\n",
                r.sharp_concave_edges, r.narrow_gaps, r.large_triangles, r.small_triangles);
    std::printf("  \"findings\": [");
    for (std::size_t k = 0; k < r.findings.size(); ++k)
      std::printf("%s\n    {\"severity\": %d, \"what\": \"%s\", \"action\": \"%s\"}", k ? "," : "", static_cast<int>(r.findings[k].severity),
                  json_escape(r.findings[k].what).c_str(), json_escape(r.findings[k].action).c_str());
    std::printf("\n  ],\n  \"seconds\": %.6f,\n  \"verdict\": \"%s\",\n  \"exit_status\": %d\n}\n", r.seconds, verdict_name(r.verdict),
                static_cast<int>(r.verdict));
  } else {
    std::printf("%s\n", f.file.c_str());
    std::printf("  %zu vertices, %zu triangles, %zu part(s)%s\n", r.vertices, r.triangles, r.components,
                f.scale != 1.0 ? fmt::format(" (scaled by {})", f.scale).c_str() : "");
    std::printf("  bounds (%.4g, %.4g, %.4g) .. (%.4g, %.4g, %.4g); units: %s", r.bounds.min.x(), r.bounds.min.y(), r.bounds.min.z(),
                r.bounds.max.x(), r.bounds.max.y(), r.bounds.max.z(), r.units_guess.c_str());
    if (r.suggested_scale != 1.0) std::printf(" (--scale %g would make it metres)", r.suggested_scale);
    // The importer gives every face its own corners; their welding is a note below, not a defect of the file.
    std::printf("\n  boundary edges %zu in %zu loop(s), non-manifold %zu, inconsistent %zu, degenerate %zu\n",
                r.boundary_edges, r.open_loops, r.non_manifold_edges, r.inconsistent_edges, r.degenerate_triangles);
    // The signed volume means something only for a closed, consistently oriented surface.
    if (r.boundary_edges > 0 || r.non_manifold_edges > 0)
      std::printf("  enclosed volume: none (the surface is not closed)\n");
    else if (r.inconsistent_edges > 0)
      std::printf("  enclosed volume: not defined (flipped triangles)\n");
    else
      // Read as metres; a model that looks like millimetres also gets its volume at the suggested scale.
      std::printf("  enclosed volume %.6g m^3%s (%s)\n", std::abs(r.signed_volume),
                  r.suggested_scale != 1.0 ? fmt::format(" as read, {:.6g} m^3 at --scale {}", std::abs(r.signed_volume) * std::pow(r.suggested_scale, 3),
                                                         r.suggested_scale).c_str() : "",
                  r.signed_volume >= 0 ? "normals outward" : "normals inward");
    if (r.fluid_volume >= 0)
      std::printf("  fill to %.4g m: %s%.6g m^3 of fluid%s\n", r.fill_height, r.fill_estimated ? "about " : "", r.fluid_volume,
                  r.particles_estimate >= 0 ? fmt::format(", about {:.0f} particles at l0 = {} m", r.particles_estimate, f.options.l0).c_str() : "");
    for (const auto& finding : r.findings)
      std::printf("  %s: %s; %s\n", finding.severity == geometry::Verdict::unusable ? "error" : finding.severity == geometry::Verdict::warnings ? "warning" : "note",
                  finding.what.c_str(), finding.action.c_str());
    std::printf("  verdict: %s (checked in %.3f s)\n", verdict_name(r.verdict), r.seconds);
  }
  if (!f.repair_out.empty()) {
    geometry::RepairLog log;
    const geometry::TriangleMesh fixed = geometry::repair_mesh(mesh, log);
    geometry::write_stl(fixed, f.repair_out);
    std::fprintf(stderr, "repaired -> %s: welded %zu vertices, dropped %zu degenerate triangles, flipped %zu for consistency%s\n",
                 f.repair_out.c_str(), log.welded, log.dropped_degenerate, log.flipped_for_consistency,
                 log.flipped_outward ? ", flipped outward" : "");
  }
  return static_cast<int>(r.verdict);
}

}  // namespace slosh::app
