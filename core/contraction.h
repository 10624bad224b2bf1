// Laplacian mesh contraction (Au et al. 2008, with Madaras et al. 2010 section 6).
#pragma once
#include <Eigen/Core>

#include "core/progress.h"

namespace meshrig {

enum class ContractionLaplacian { cotangent, fixed, intrinsic_delaunay };

struct ContractionOptions {
  // Initial contraction weight W_L0 = wl0_scale / sqrt(mean face area), the area taken on
  // the normalized mesh (unit bounding-box diagonal), so the start does not depend on size.
  double wl0_scale = 0.1;
  double sl = 3.0;          // W_L is multiplied by this each iteration...
  double wl_max = 2048.0;   // ...up to this multiple of W_L0
  double wh0 = 1.0;         // initial attraction weight W_H0
  double wh_max = 10000.0;  // cap of W_H,i = W_H0 * sqrt(A0_i / At_i)
  int max_iterations = 20;
  double stop_area_ratio = 1e-4;    // stop once total area / initial area is below this
  double stop_volume_ratio = 1e-3;  // or |volume| / initial |volume| below this
  // The Laplacian of each iteration (docs/extraction.md, "Stability and resolution independence"):
  // cotangent: recomputed on the contracting mesh (Au 2008); its slivers make the solve ill
  //   conditioned (a 1e-5 diagonal jitter of man's proxy moves the result by 0.043);
  // fixed: the input's cotangent Laplacian for every iteration: well conditioned (1.1e-5)
  //   and the area never grows again, but limbs retract further (tails are lost);
  // intrinsic_delaunay: recomputed, on the intrinsic Delaunay triangulation of the
  //   contracting mesh (core/laplacian.h): well conditioned (1.5e-5) and contracts further
  //   (area ratio 0.04 instead of 0.13 on man); the later stages are tuned for cotangent.
  ContractionLaplacian laplacian = ContractionLaplacian::cotangent;
};

struct ContractionStats {
  int iterations = 0;         // solves whose result was kept
  double area_ratio = 1.0;    // final area / initial area
  double volume_ratio = 1.0;  // final |volume| / initial |volume|
  bool reverted = false;      // the last iteration degraded (area grew) and was dropped
};

// Contracts a closed mesh towards its curve skeleton.
// @param[in]  V  #V by 3 positions of a closed manifold mesh (any size and position)
// @param[in]  F  #F by 3 triangles
// @param[out] C  #V by 3 contracted positions, in the coordinates of V
// Internally the mesh is centred and scaled to a unit bounding-box diagonal; the sparse
// Cholesky (LDLT) of (L^T W_L^2 L + W_H^2) is analysed once, then only refactored.
// Progress stage: "contraction". Throws Error(internal) if the solve fails at the start.
void contract(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::MatrixXd& C,
              const ContractionOptions& options = {}, const Progress& progress = {},
              ContractionStats* stats = nullptr);

// One-ring areas: for each vertex the summed area of its incident faces (#V).
Eigen::VectorXd one_ring_areas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
// Signed volume enclosed by a closed mesh (divergence theorem).
double signed_volume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

}  // namespace meshrig
