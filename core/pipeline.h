// The rigging pipeline as one call: mesh -> skeleton -> weights, with per-stage timings.
#pragma once
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/contraction.h"
#include "core/fit.h"
#include "core/mesh.h"
#include "core/progress.h"
#include "core/skeleton.h"

namespace meshrig {

// The fit rules of the stable extraction (the default; see set_extraction): band chains
// (chain_spacing 0.06, by fast marching: chain_fast_marching; from their cross-section at a
// loop's cut: chain_cut_radii 12) ending at the band nearest their top
// (chain_top_anchor 0.3), junction clusters (junction_merge_radii 0.95) at their saddle bands
// (junction_saddle_width 0.01, over a branch's leaves within 4% of its nearest along the
// bones, junction_leaf_tie 0.04, or within 25% straight, junction_straight_tie 0.25), inner
// branches resampled from their upper junction (inner_resample) at their cross-sections'
// centroids (inner_section_reach 0.1), tips at the centres of their tops (tip_plateau 0.01),
// tipless twigs dropped (twig_length 0.16), leaves at flat cuts' centroids
// (flat_cut_span 0.5), a blob's junction at its patch's centroid (junction_patch_area 0.13),
// leaves pulled to weak tips (weak_tip_persistence 0.02), no split for a bone that only
// grazes the margin (split_graze_samples 4), split_reach 0.5, min_bone 0.015 and
// medial_reach 0.05.
// FitOptions' own defaults are the qem extraction's.
// The fields that differ between the extractions, set for one: the stable values above, or
// FitOptions' defaults (qem). The rest of `f` (a caller's own settings) stays.
inline void set_fit_mode(FitOptions& f, bool stable) {
  const FitOptions qem;
  f.chain_spacing = stable ? 0.06 : qem.chain_spacing;
  f.chain_fast_marching = stable ? true : qem.chain_fast_marching;
  f.chain_cut_radii = stable ? 12.0 : qem.chain_cut_radii;
  f.junction_merge_radii = stable ? 0.95 : qem.junction_merge_radii;
  f.junction_saddle_width = stable ? 0.01 : qem.junction_saddle_width;
  f.junction_leaf_tie = stable ? 0.04 : qem.junction_leaf_tie;
  f.junction_straight_tie = stable ? 0.25 : qem.junction_straight_tie;
  f.split_graze_samples = stable ? 4 : qem.split_graze_samples;
  f.chain_top_anchor = stable ? 0.3 : qem.chain_top_anchor;
  f.inner_resample = stable ? true : qem.inner_resample;
  f.tip_plateau = stable ? 0.01 : qem.tip_plateau;
  f.split_reach = stable ? 0.5 : qem.split_reach;
  f.min_bone = stable ? 0.015 : qem.min_bone;
  f.medial_reach = stable ? 0.05 : qem.medial_reach;
  f.inner_section_reach = stable ? 0.1 : qem.inner_section_reach;
  f.twig_length = stable ? 0.16 : qem.twig_length;
  f.flat_cut_span = stable ? 0.5 : qem.flat_cut_span;
  f.junction_patch_area = stable ? 0.13 : qem.junction_patch_area;
  f.weak_tip_persistence = stable ? 0.02 : qem.weak_tip_persistence;
}

inline FitOptions stable_fit() {
  FitOptions f;
  set_fit_mode(f, true);
  return f;
}

// The band chains' spacing (FitOptions::chain_spacing) at a detail, as a factor: 2 at 0,
// 1 at the default 0.5, 0.5 at 1 (2^(1 - 2 detail)).
inline double chain_spacing_scale(double detail) {
  return std::exp2(1.0 - 2.0 * detail);
}

struct RigOptions {
  // 0..1: fewer joints (0) to more joints and fidelity (1): the joint tree's longest
  // stretch and, in the stable extraction, the band chains' spacing (chain_spacing_scale).
  double detail = 0.5;
  int max_joints = 0;      // 0: no cap; else the joint tree is simplified to at most this many
  int max_influences = 4;  // joints per vertex in the weights, 1..8
  bool compute_weights = true;
  // Skeleton extraction contracts a decimated proxy of about this many vertices (the full
  // mesh when smaller); 500..50000.
  int proxy_vertices = 3000;
  // The extraction; these defaults are the stable one's (set_extraction; README, "Skeleton
  // extraction"). remesh_proxy: the proxy is the isotropic remeshing (core/remesh) of a QEM
  // decimation to 4 x proxy_vertices (of the mesh itself when smaller), so every mesh is
  // contracted at the same resolution with well-shaped triangles (false: the QEM
  // decimation itself); contraction_laplacian: see ContractionOptions::laplacian.
  bool remesh_proxy = true;
  ContractionLaplacian contraction_laplacian = ContractionLaplacian::intrinsic_delaunay;
  // The fit of the joint tree to the mesh (core/fit.h); its max_joints is max_joints above.
  FitOptions fit = stable_fit();
  // With remesh_proxy: geodesic tips are also found on the QEM decimation the proxy was
  // remeshed from (by fast marching), and those the proxy lacks are passed to the fit
  // (fit_to_mesh's fine_tips): the remeshing flattens thin tails (camel's).
  bool fine_tips = true;
};

// The extraction modes of the CLI (--extraction) and the API (options.extraction):
// "stable", the default (remesh_proxy, the intrinsic Delaunay Laplacian, fine_tips and
// stable_fit(): leaves and joints move little under subdivision and with the scale), or
// "qem" (the QEM decimation as the proxy, the cotangent Laplacian, FitOptions' defaults:
// the default until session 7, which still accepts its old name "default", so stored jobs
// and scripts keep their meaning).
// Sets remesh_proxy, contraction_laplacian, fine_tips and the fit fields set_fit_mode
// sets; throws invalid_options for another name.
void set_extraction(RigOptions& options, const std::string& mode);

// The mode's current name: "stable" or "qem" (for "qem" and its old name "default");
// throws invalid_options for another name.
std::string extraction_name(const std::string& mode);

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
