// Hole filling after Liepa 2003 ("Filling holes in meshes"): every boundary loop
// of at most max_hole_edges edges is triangulated (minimum largest dihedral angle, then
// minimum area), refined to the edge density of its rim, and faired (uniform
// bi-Laplacian). An opt-in repair: intake runs it only when asked (ReadOptions).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"

namespace meshrig {

struct FillHolesOptions {
  // Holes with more boundary edges than this are left open and reported; 3..kMaxHoleEdges.
  // The triangulation costs O(n^3) in a hole's edge count n.
  int max_hole_edges = 200;
  // Refinement (Liepa's density factor alpha): a patch triangle is split at its centroid
  // while the centroid is farther than edge_scale / density from its corners, where
  // edge_scale is the mean rim edge length near them. 0: no refinement (no new vertices).
  double density = 1.41421356237309515;  // sqrt(2)
  // Move the new vertices to the bi-Laplacian (thin-plate) surface over the rim.
  bool fair = true;
};

// The largest max_hole_edges accepted: the triangulation table is n by n, and a round
// 1000-edge hole takes ~27 s and ~0.6 GB (~77k new vertices).
constexpr int kMaxHoleEdges = 1000;

enum class HoleOutcome {
  filled,
  too_large,         // more boundary edges than max_hole_edges
  not_simple,        // not one loop: inconsistently oriented faces at it, or through a vertex twice
  no_triangulation,  // every triangulation would repeat an edge the mesh has already
};
const char* to_string(HoleOutcome outcome);

// One hole and what was done to it: a loop of boundary edges. Holes touching at a vertex
// are split there (into the loops bounding each gap between the vertex's fans of faces);
// a boundary piece (connected boundary edges) that cannot be split is one not_simple hole.
struct HoleInfo {
  std::size_t edges = 0;     // boundary edges
  int smallest_vertex = -1;  // its smallest vertex index
  HoleOutcome outcome = HoleOutcome::filled;
  std::size_t vertices_added = 0, faces_added = 0;
};

struct FillHolesReport {
  std::vector<HoleInfo> holes;  // every hole, by smallest vertex index
  std::size_t holes_filled = 0, edges_filled = 0;
  std::size_t holes_left = 0, edges_left = 0;  // not filled, for any reason
  std::size_t vertices_added = 0, faces_added = 0;
};

// Throws Error(invalid_options) naming the bad option.
void validate(const FillHolesOptions& options);

// Fills the holes of (V, F).
// @param[in]  V    #V by 3 positions
// @param[in]  F    #F by 3 triangles over V (any mesh; non-manifold parts are left alone)
// @param[out] FV   #FV by 3: V, then the new vertices (FV.topRows(#V) == V)
// @param[out] FF   #FF by 3: F, then the new triangles, oriented like the faces around
//                  each hole (FF.topRows(#F) == F)
// Returns per-hole outcomes. Deterministic. FV/FF may not alias V/F. Progress stage
// "fill_holes" (the fraction of boundary edges done), also inside a large hole's steps.
FillHolesReport fill_holes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::MatrixXd& FV,
                           Eigen::MatrixXi& FF, const FillHolesOptions& options = {},
                           const Progress& progress = {});

// Fills the holes of mesh.V / mesh.F in place and adds the counts to mesh.holes_filled and
// mesh.hole_edges_filled. input_V, input_F and input_to_welded stay as they are: the new
// vertices belong to no input vertex, the new faces to no input face.
FillHolesReport fill_holes(Mesh& mesh, const FillHolesOptions& options = {},
                           const Progress& progress = {});

}  // namespace meshrig
