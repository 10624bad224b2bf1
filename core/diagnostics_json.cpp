#include "core/diagnostics_json.h"

namespace meshrig {

nlohmann::json to_json(const Diagnostics& d) {
  nlohmann::json j;
  j["format"] = to_string(d.intake.format);
  j["input"] = {
      {"vertices", d.intake.input_vertices},
      {"faces", d.intake.input_faces},
      {"triangles", d.intake.triangles},
      {"polygons_triangulated", d.intake.polygons_triangulated},
      {"degenerate_faces_dropped", d.intake.degenerate_faces_dropped},
      {"unreferenced_vertices_dropped", d.intake.unreferenced_vertices_dropped},
      {"vertices_welded", d.intake.vertices_welded},
  };
  j["fill_holes"] = {
      {"max_edges", d.intake.fill_max_edges},  // 0: not filled
      {"holes_filled", d.intake.holes_filled},
      {"edges_filled", d.intake.hole_edges_filled},
      {"holes_left", d.intake.holes_left},
      {"edges_left", d.intake.hole_edges_left},
      {"vertices_added", d.intake.fill_vertices_added},
      {"faces_added", d.intake.fill_faces_added},
  };
  j["vertices"] = d.vertices;
  j["faces"] = d.faces;
  j["components"] = d.components;
  j["component_faces"] = d.component_faces;
  j["boundary_edges"] = d.boundary_edges;
  j["boundary_loops"] = d.boundary_loops;
  j["non_manifold_edges"] = d.non_manifold_edges;
  j["non_manifold_vertices"] = d.non_manifold_vertices;
  j["orientation_consistent"] = d.orientation_consistent;
  j["inconsistent_edges"] = d.inconsistent_edges;
  j["genus"] = d.genus;
  j["closed_manifold"] = d.closed_manifold();
  j["bbox"] = {{"min", d.bbox_min}, {"max", d.bbox_max}};
  return j;
}

}  // namespace meshrig
