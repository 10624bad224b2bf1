// Cotangent Laplacian, robust to degenerate and obtuse triangles.
#pragma once
#include <limits>

#include <Eigen/Core>
#include <Eigen/Sparse>

namespace meshrig {

struct LaplacianOptions {
  // Faces with area below this (in the units of V squared) contribute nothing.
  double min_face_area = 1e-12;
  // |cot| of every angle is clamped to this (57.29 ~ angles clamped to [1°, 179°]).
  double max_abs_cot = 57.29;
  // A vertex whose cotangent weights sum to (nearly) zero, or are not finite,
  // falls back to uniform weights for its row.
  double min_row_weight = 1e-12;
  // Edge weights below this are raised to it (0 drops the negative weights of obtuse
  // pairs; the default keeps signed cotangents, which contract limbs better).
  double min_edge_weight = -std::numeric_limits<double>::infinity();
};

// Cotangent Laplacian L (symmetric up to the uniform fallback rows).
// @param[in]  V  #V by 3 vertex positions
// @param[in]  F  #F by 3 triangles (indices into V)
// @param[out] L  #V by #V sparse; off-diagonal L(i,j) = (cot a_ij + cot b_ij) / 2 for
//                every edge ij, diagonal L(i,i) = minus the sum of its row's off-diagonals
//                (so L * ones == 0, L is negative semi-definite). The sparsity pattern
//                depends only on F (one entry per edge and per vertex, even when zero).
void cotangent_laplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                         Eigen::SparseMatrix<double>& L, const LaplacianOptions& options = {});

// Intrinsic Delaunay cotangent Laplacian (Bobenko and Springborn 2007; Sharp and Crane 2020):
// the edge lengths of (V, F) are flipped intrinsically (no vertex moves) until every edge is
// Delaunay (opposite angles summing to at most pi), then the cotangent weights are taken on
// that triangulation. Every edge weight is then >= 0 (beside a face whose lengths are no
// longer a triangle it is clamped to 0), so L stays well conditioned on meshes with slivers
// and obtuse triangles (a contracting mesh has many).
// @param[in]  V  #V by 3 vertex positions
// @param[in]  F  #F by 3 triangles of a manifold mesh (an edge with no second face is not flipped)
// @param[out] L  #V by #V sparse, symmetric, negative semi-definite, L * ones == 0. The
//                pattern follows the intrinsic triangulation, so it may differ from F's.
// @return the number of flips (at most 20 #F). Deterministic.
int intrinsic_delaunay_laplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                 Eigen::SparseMatrix<double>& L);

// Uniform (graph) Laplacian with the same pattern: L(i,j) = 1 per edge, L(i,i) = -degree.
void uniform_laplacian(int num_vertices, const Eigen::MatrixXi& F, Eigen::SparseMatrix<double>& L);

}  // namespace meshrig
