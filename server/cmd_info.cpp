// `meshrig info MESH`: reads a mesh and prints its intake diagnostics.
#include <cstdio>
#include <optional>
#include <string>

#include "core/diagnostics_json.h"
#include "core/error.h"
#include "core/fill_holes.h"
#include "core/intake.h"
#include "server/args.h"
#include "server/commands.h"

namespace meshrig::cli {

namespace {

std::string list(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < 16; ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  if (v.size() > 16) s += ", ...";
  return s;
}

}  // namespace

int cmd_info(int argc, char** argv) {
  CommandSpec spec{
      "info",
      "meshrig info MESH [options]",
      "Read a mesh (OBJ, OFF, PLY, STL; ASCII or binary) and print its diagnostics:\n"
      "counts, components, boundary, manifoldness, orientation, genus, bounding box,\n"
      "and whether the skeleton can take it. Exit 0 if the file reads, 1 if not.",
      {{"json", "", "print the diagnostics as one JSON object"},
       {"format", "F", "obj, off, ply or stl", "from the extension, else sniffed"},
       {"max-vertices", "N", "reject meshes with more input vertices",
        std::to_string(ReadOptions{}.max_vertices)},
       {"max-faces", "N", "reject meshes with more triangles",
        std::to_string(ReadOptions{}.max_faces)},
       {"max-bytes", "N", "reject larger files", std::to_string(ReadOptions{}.max_bytes)},
       {"fill-holes", "N", "fill holes of at most N boundary edges first (3..1000)",
        std::to_string(FillHolesOptions{}.max_hole_edges) + " when given", 0, "", true}},
      1,
      1};
  const std::optional<Args> parsed = parse_or_help(spec, argc, argv);
  if (!parsed) return 0;
  const Args& a = *parsed;
  ReadOptions opt;
  if (auto f = a.get("format")) {
    try {
      opt.format = parse_format(*f);
    } catch (const Error& e) {
      throw Error(ErrorCode::invalid_options, std::string("--format: ") + e.what());
    }
  }
  const long long big = 1ll << 40;
  opt.max_vertices = static_cast<std::size_t>(
      a.get_int("max-vertices", static_cast<long long>(opt.max_vertices), 1, big));
  opt.max_faces = static_cast<std::size_t>(
      a.get_int("max-faces", static_cast<long long>(opt.max_faces), 1, big));
  opt.max_bytes = static_cast<std::size_t>(
      a.get_int("max-bytes", static_cast<long long>(opt.max_bytes), 1, big));
  if (a.flag("fill-holes"))
    opt.fill_holes = static_cast<int>(
        a.get_or("fill-holes", "").empty()
            ? FillHolesOptions{}.max_hole_edges
            : a.get_int("fill-holes", 0, 3, kMaxHoleEdges));
  const std::string& path = a.positionals[0];

  IntakeReport report;
  Mesh mesh = read_mesh_file(path, opt, &report);
  Diagnostics d = diagnose(mesh, report);
  // An open mesh read without filling: what --fill-holes would do.
  std::optional<FillHolesReport> would;
  if (opt.fill_holes == 0 && d.boundary_edges > 0) {
    Mesh copy = mesh;
    would = fill_holes(copy);
  }
  std::string verdict, code, message;
  bool riggable = true;
  try {
    require_riggable(d);
  } catch (const Error& e) {
    riggable = false;
    code = to_string(e.code());
    message = e.what();
    verdict = code + ": " + message;
  }
  if (a.flag("json")) {
    nlohmann::json j = to_json(d);
    j["file"] = path;
    j["riggable"] = riggable;
    if (!riggable) j["riggable_error"] = {{"code", code}, {"message", message}};
    if (would)
      j["fillable"] = {{"max_edges", FillHolesOptions{}.max_hole_edges},
                       {"holes", would->holes_filled},
                       {"edges", would->edges_filled},
                       {"holes_left", would->holes_left},
                       {"edges_left", would->edges_left}};
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  const auto& r = d.intake;
  std::printf("file:          %s (%s)\n", path.c_str(), to_string(r.format));
  std::printf(
      "input:         %zu vertices, %zu faces (%zu polygons triangulated into %zu triangles)\n",
      r.input_vertices, r.input_faces, r.polygons_triangulated, r.triangles);
  std::printf(
      "cleanup:       %zu vertices welded, %zu unreferenced vertices and %zu degenerate faces "
      "dropped\n",
      r.vertices_welded, r.unreferenced_vertices_dropped, r.degenerate_faces_dropped);
  std::printf("mesh:          %zu vertices, %zu triangles\n", d.vertices, d.faces);
  std::printf("components:    %zu\n", d.components);
  std::printf("boundary:      %zu edges in %zu loops%s\n", d.boundary_edges, d.boundary_loops,
              d.boundary_edges == 0 ? " (closed)" : "");
  if (r.fill_max_edges > 0)
    std::printf(
        "holes filled:  %zu holes (%zu edges) with %zu new vertices and %zu triangles; %zu holes "
        "(%zu edges) left open (limit %d edges)\n",
        r.holes_filled, r.hole_edges_filled, r.fill_vertices_added, r.fill_faces_added,
        r.holes_left, r.hole_edges_left, r.fill_max_edges);
  if (would)
    std::printf("fillable:      %zu holes (%zu edges) with --fill-holes; %zu holes (%zu edges) would "
                "stay open\n",
                would->holes_filled, would->edges_filled, would->holes_left, would->edges_left);
  std::printf("non-manifold:  %zu edges, %zu vertices\n", d.non_manifold_edges,
              d.non_manifold_vertices);
  if (d.orientation_consistent)
    std::printf("orientation:   consistent\n");
  else
    std::printf("orientation:   inconsistent (%zu edges)\n", d.inconsistent_edges);
  std::printf("genus:         %s (per component; -1: open or non-manifold)\n",
              list(d.genus).c_str());
  std::printf("bbox:          [%g, %g, %g] .. [%g, %g, %g]\n", d.bbox_min[0], d.bbox_min[1],
              d.bbox_min[2], d.bbox_max[0], d.bbox_max[1], d.bbox_max[2]);
  if (riggable)
    std::printf("riggable:      yes\n");
  else
    std::printf("riggable:      no (%s)\n", verdict.c_str());
  return 0;
}

}  // namespace meshrig::cli
