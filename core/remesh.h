// Isotropic remeshing of a closed 2-manifold to about a target vertex count (Botsch and
// Kobbelt 2004, "A remeshing approach to multiresolution modeling"): the result depends on
// the surface's shape, not on how the input was triangulated or how fine it was.
#pragma once
#include <Eigen/Core>

#include "core/progress.h"

namespace meshrig {

struct RemeshOptions {
  // The target edge length L is derived from the surface area A so that the result has
  // about this many vertices: A = 2 N sqrt(3) / 4 L^2 (an equilateral closed mesh); after
  // each round but the last two, L is rescaled by sqrt(count / N) (by at most 10%), which
  // brings the count within about 2% (measured on the shared meshes). 4 or more.
  int target_vertices = 3000;
  // Rounds of split (> 4/3 L), collapse (< 4/5 L), valence flips, tangential relaxation and
  // projection onto the input. 1..100. Measured on man.off: 4 rounds leave 2660 vertices
  // (the count feedback has not settled) and a 13 degree smallest angle, 6 give 21 degrees
  // and 74% valence 6, 8 give 23 degrees and 77%; 10 are no better.
  int iterations = 8;
  // After the rounds, move each vertex along its normal by 3/4 of the mean gap between its
  // faces' centroids and the input (at most 0.08 L): vertices exactly on the surface leave
  // convex parts' faces inside it and lose about 1.5% of the volume at 3000 vertices.
  bool keep_volume = true;
  // Curvature adaptivity c (0: isotropic, as by default). Where the largest normal
  // curvature k (measured on the current mesh each round, on the input in the first)
  // exceeds c / L, edges aim at L sqrt(c / (k L)) instead of L, down to min_scale L; the
  // count feedback then lengthens L elsewhere. Measured on man.off at 3000 vertices with
  // c = 0.4: input -> output distance 0.019 instead of 0.030 diagonals (fingers keep more
  // of their shape), smallest angle 7 instead of 23 degrees, 81% instead of 99.8% of the
  // edges within [0.6 L, 1.4 L]. c >= 0, min_scale in (0, 1].
  double adaptive = 0;
  double min_scale = 0.3;
  // A collapse is refused when the merged vertex (the edge's midpoint) would lie farther
  // than max_error L from the input (0: no check), so that an edge across a thin part is
  // not collapsed into its inside (man.off: 0.039 -> 0.030 diagonals input -> output).
  double max_error = 0.1;
};

// Remeshes (V, F) into a mesh of nearly equilateral triangles with edges of about L.
// @param[in]  V    #V by 3 positions of a closed, manifold mesh (the pipeline passes a
//                  unit-diagonal one)
// @param[in]  F    #F by 3 triangles over V
// @param[out] RV   #RV by 3 positions on the input surface (within 0.08 L with keep_volume)
// @param[out] RF   #RF by 3 triangles over RV: closed, manifold, same genus and orientation
// @param[out] map  #V: for each input vertex, the nearest row of RV whose vertex normal
//                  agrees with its own (positive dot product), so that it stays on the same
//                  sheet where two parts touch; the plain nearest when none is near
// Progress stage: "remesh". Deterministic. Throws Error(invalid_options) for options out of
// range, Error(empty_mesh) for fewer than 4 faces, Error(malformed_file) for bad indices,
// Error(open_mesh) for boundary edges, Error(non_manifold) for an edge of more than two faces,
// a vertex with more than one fan or a non-orientable surface. Inconsistently oriented input
// is reoriented first (outward, by the signed volume); consistent input keeps its orientation.
void remesh_isotropic(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::MatrixXd& RV,
                      Eigen::MatrixXi& RF, Eigen::VectorXi& map, const RemeshOptions& options = {},
                      const Progress& progress = {});

}  // namespace meshrig
