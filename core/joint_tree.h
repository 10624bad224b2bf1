// Joint tree: from a curve skeleton (a graph of many nodes, possibly with cycles) to the
// tens of named joints of a rig.
#pragma once
#include <vector>

#include <Eigen/Core>

#include "core/skeleton.h"
#include "core/surgery.h"

namespace meshrig {

class WindingNumber;

struct JointTreeOptions {
  // 0..1: fewer joints (0) to more joints (1). Sets the bone length along a branch:
  // at most lerp(max_segment_radii_coarse, max_segment_radii_fine, detail) local radii.
  double detail = 0.5;
  int max_joints = 0;  // 0: no cap; else the least important joints are removed down to this
  double max_segment_radii_coarse = 12.0;
  double max_segment_radii_fine = 3.0;
  // A bend whose deviation exceeds this many local radii keeps its node (Douglas-Peucker).
  double bend_radii = 0.5;
  // End branches shorter than this many radii of the node they hang from are pruned...
  double prune_radii = 1.2;
  // ...unless their mesh region reaches farther than this many radii from that node
  // (contraction retracts limb ends, so a short branch may stand for a long limb).
  double prune_reach_radii = 1.8;
  // ...or unless, along the twig, its region sticks out of the region of that node by at
  // least this many of the twig's own radii (a head above a broad shoulder node).
  double prune_protrude_radii = 1.5;
  // ...or unless it, or its mesh region's reach from that node, is at least this long (in
  // the units of the curve: the pipeline's unit bounding-box diagonal): a twig that long is
  // a limb, however broad the node it hangs from (a thumb beside a fist whose curve
  // skeleton has a handful of nodes; the fist's knuckles, whose twig contraction may stop
  // short).
  double prune_keep_length = 0.15;
  // A cycle shorter than this many local radii (the larger at its cut) is a loop inside a
  // limb, not a handle: of the two chains its cut leaves, the shorter is dropped.
  double cycle_radii = 12.0;
  // A cycle shorter than fusion_radii local radii with an arc between two of its junctions
  // whose nodes' mean radius is under fusion_thin times that of the cycle's other nodes is
  // an appendage whose end is fused to a limb (elephant's tail, a ring with its tip grown
  // into the thigh): the cycle is cut at the arc's end by the junction farther from the
  // root, so the arc stays one chain, and its leaf is reported (FusedEnd). 0: off.
  double fusion_radii = 7.0;
  double fusion_thin = 0.45;
  // The root is the node of largest region volume (area x radius): a torso. On a curve
  // that is mostly loop (at least loop_fraction of its length on cycles: a knot, a ring)
  // that node is a matter of sampling, so there the root is a thickest place: a peak (no
  // higher node within root_smoothing) of the area-weighted mean radius over a Gaussian
  // window of root_smoothing (curve units: the pipeline's unit diagonal) along the curve;
  // of the peaks within root_tie (a fraction) of the highest, the one nearest the origin
  // (the pipeline's bounding-box centre). 0: off.
  double root_smoothing = 0.1;
  double root_tie = 0.04;
  double loop_fraction = 0.75;
  // Branch points joined by a path shorter than this many local radii are merged.
  double merge_radii = 0.8;
  // If set, a bone whose samples leave the mesh (winding number <= 0.5) is split at the
  // curve-skeleton node between its ends that lies farthest from it, when there is one.
  const WindingNumber* inside = nullptr;
};

// Per curve-skeleton node: region area and local radius, measured on the mesh.
struct NodeStats {
  Eigen::VectorXd area;    // #N summed one-third face areas of the node's vertices
  Eigen::VectorXd radius;  // #N area-weighted mean distance from the node to its vertices
  std::vector<std::vector<Eigen::Vector3d>> points;  // #N: the positions of the node's vertices
};

NodeStats node_stats(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const CurveSkeleton& s);

// A leaf at the cut of a fused appendage (JointTreeOptions::fusion_radii): its joint, and
// the curve nodes on the other side of the fusion (the cycle's other nodes but the near
// junction, and the far junction's neighbours off the cycle), whose mesh regions the
// appendage's chain must not cross.
struct FusedEnd {
  int joint = -1;
  std::vector<int> walled_nodes;
};

// Builds the joint tree.
// @param[in]  s      the refined curve skeleton (nodes in the coordinates of V)
// @param[in]  stats  from node_stats
// @param[out] node_joint  #N: the joint that represents each curve-skeleton node
// @param[out] fused  the leaves at fused appendages' cuts that are still leaves of the tree
// @return the skeleton: joint 0 is the root (the node of largest region volume, area times
//   radius); every cycle is cut; parents come before children; names are unique:
//   "root", then "limb_<b>_<k>" for the k-th joint (1-based) of branch b, branches
//   numbered 1.. from the root outwards, the last joint of an end branch "limb_<b>_end".
Skeleton build_joint_tree(const CurveSkeleton& s, const NodeStats& stats,
                          const JointTreeOptions& options, Eigen::VectorXi* node_joint = nullptr,
                          std::vector<FusedEnd>* fused = nullptr);

}  // namespace meshrig

