// The rigging pipeline as one call: mesh -> skeleton -> weights, with per-stage timings.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/contraction.h"
#include "core/fit.h"
#include "core/mesh.h"
#include "core/progress.h"
#include "core/skeleton.h"

namespace meshrig {

struct RigOptions {
  double detail = 0.5;     // 0..1: fewer joints (0) to more joints and fidelity (1)
  int max_joints = 0;      // 0: no cap; else the joint tree is simplified to at most this many
  int max_influences = 4;  // joints per vertex in the weights, 1..8
  bool compute_weights = true;
  // Skeleton extraction contracts a decimated proxy of about this many vertices (the full
  // mesh when smaller); 500..50000.
  int proxy_vertices = 3000;
  // Measured alternatives, off by default (README, "Skeleton extraction"; stability_bench):
  // remesh_proxy: the proxy is the isotropic remeshing (core/remesh) of a QEM decimation to
  // 4 x proxy_vertices (of the mesh itself when smaller), so every mesh is contracted at
  // the same resolution with well-shaped triangles; contraction_laplacian: see
  // ContractionOptions::laplacian.
  bool remesh_proxy = false;
  ContractionLaplacian contraction_laplacian = ContractionLaplacian::cotangent;
  // The fit of the joint tree to the mesh (core/fit.h); its max_joints is max_joints above.
  FitOptions fit;
  // With remesh_proxy: geodesic tips are also found on the QEM decimation the proxy was
  // remeshed from, and those the proxy lacks are passed to the fit (fit_to_mesh's
  // fine_tips): the remeshing flattens thin tails (camel's).
  bool fine_tips = false;
};

// The extraction modes of the CLI (--extraction) and the API (options.extraction):
// "default" (a QEM proxy, cotangent Laplacian) or "stable" (remesh_proxy, the intrinsic
// Delaunay Laplacian, fine_tips, and the fit's chain_spacing 0.06, junction_merge_radii
// 0.95, split_reach 0.5, min_bone 0.015 and medial_reach 0.05: leaves and joints move little under
// jitter and subdivision; elephant's tail, fused to its leg, is lost).
// Throws invalid_options for another name.
void set_extraction(RigOptions& options, const std::string& mode);

struct RigResult {
  Skeleton skeleton;
  SkinWeights weights;                                        // empty when compute_weights is false
  std::vector<std::pair<std::string, double>> stage_seconds;  // in pipeline order
  // #input_V: the joint whose mesh region each input vertex belongs to (-1: unreferenced).
  Eigen::VectorXi vertex_joint;
};

// Checks the options; throws Error(invalid_options) naming the bad one.
void validate(const RigOptions& options);

// Extracts the skeleton and (optionally) the weights. The mesh must be riggable
// (see require_riggable). Progress reports every stage; cancellation throws Error(canceled).
RigResult rig_mesh(const Mesh& mesh, const RigOptions& options, const Progress& progress = {});

// Skins with a given skeleton (validated first: Error(invalid_skeleton)).
RigResult skin_mesh(const Mesh& mesh, const Skeleton& skeleton, const RigOptions& options,
                    const Progress& progress = {});

}  // namespace meshrig
