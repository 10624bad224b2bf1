// The intake diagnostics as JSON (shared by `meshrig info --json` and the HTTP API).
#pragma once
#include <nlohmann/json.hpp>

#include "core/intake.h"

namespace meshrig {

// {"format", "input": {...counts}, "fill_holes": {"max_edges" (0: off), "holes_filled",
//  "edges_filled", "holes_left", "edges_left", "vertices_added", "faces_added"}, "vertices", "faces", "components", "boundary_edges",
//  "boundary_loops", "non_manifold_edges", "non_manifold_vertices",
//  "orientation_consistent", "inconsistent_edges", "genus": [...], "component_faces": [...],
//  "closed_manifold", "bbox": {"min": [x,y,z], "max": [x,y,z]}}
nlohmann::json to_json(const Diagnostics& d);

}  // namespace meshrig
