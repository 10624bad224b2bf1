// Fitting the joint tree to the mesh: contraction retracts the ends of limbs and surgery
// leaves straight bones across bends, so after the joint tree is built (1) every leaf joint
// moves out to the cap of the mesh region its end branch represents, (2) a joint outside
// the mesh (or within the margin of its surface) moves to the middle of the cross-section
// nearest to it when that is near, else a little inwards along the surface normal, and
// (3) a bone that leaves the mesh gets a joint at the middle of the cross-section where it
// leaves.
#pragma once
#include <vector>

#include <Eigen/Core>

#include "core/skeleton.h"

namespace meshrig {

class WindingNumber;

struct FitOptions {
  // The cap is the part of the end branch's region whose distance from where the branch
  // starts is within cap_radii local radii of the largest such distance.
  double cap_radii = 0.5;
  // The end branch's region is extended by the mesh beyond the leaf (along its bone) within
  // this many local radii of the bone's line, connected to the leaf's region.
  double beyond_radii = 2.0;
  // 0: off. Else a leaf whose end is a flat cut (a hand cut off at the wrist) moves towards
  // the cut's area centroid instead of its cap's: on a cut at a slant to the branch the cap
  // is a crescent at the far rim, which moves with the sampling. The cut is the patch of the
  // end branch's region grown from the cap vertex whose normal faces most along the branch
  // (within 45 degrees), over vertices whose normals have a dot product of at least
  // flat_cut_normal_dot with that vertex's. It counts when its area-weighted RMS distance
  // from its plane is at most flat_cut_rms of its radius (sqrt(area / pi)) and that radius
  // is at least flat_cut_span local radii and flat_cut_min_radius diagonals. Measured on
  // the proxies: the fist's wrist cut has RMS 0.018-0.021 and span 0.65-1.01; rounded
  // ends 0.045 and more; the flat spots of cactus's base and the femur's end span 0.37-0.49;
  // smaller flat spots (hooves, radius 0.02-0.026) come and go with the sampling.
  double flat_cut_span = 0.0;
  double flat_cut_normal_dot = 0.9;
  double flat_cut_rms = 0.035;
  double flat_cut_min_radius = 0.035;
  // Moved and added joints keep this margin (in bounding-box diagonals) inside the mesh:
  // the checks run on the decimated proxy, the margin covers its distance to the input.
  double margin = 0.005;
  // A joint not inside by the margin moves to the middle of the chord inwards from its
  // nearest surface vertex; with medial_reach > 0 only when that is within medial_reach
  // (diagonals), else it steps in along that vertex's normal (at most 8 margins), as a leaf
  // always does. From a sole or a crotch the chord runs along the limb: in the stable mode
  // homer's pelvis junction went 0.15 up the belly.
  double medial_reach = 0.0;
  // Bone samples count as inside with this margin (diagonals; 0: plain winding number).
  double sample_margin = 0.0025;
  // Points checked along each bone (the bone is inside when all of them are).
  int bone_samples = 20;
  // A bone that leaves the mesh is split at most this many times over (2^depth - 1 joints).
  int max_split_depth = 3;
  // 0: off. Else a bone that only grazes the margin (no sample outside the proxy, at most
  // this many within sample_margin of its surface) is not split: Loop subdivision shrinks
  // cow's hock a little, and its bones came within the margin (3 and 1 samples) and were
  // split after subdivision only (0.034 diagonals apart).
  int split_graze_samples = 0;
  // 0: no cap; else no joint is added once the skeleton has this many.
  int max_joints = 0;
  // A joint closer than this (diagonals) to its parent is merged into it (joints moved to
  // the same cross-section middle would give zero-length bones, which rigs cannot orient);
  // no joint is added (keep_inside_input, band chains) that makes a shorter bone.
  double min_bone = 0.001;
  // Geodesic tips (core/geodesic_tips) of at least this persistence (diagonals; 0: off)
  // with no leaf within tip_cover * min(persistence, tip_cover_cap) pull the leaf of the
  // end branch whose region holds them to their cap: the mesh within tip_cap (geodesic).
  // A tip held by a junction's or the root's region, or by an end branch whose leaf already
  // covers another tip, gets a new end branch to its cap from the junction (or root) at the
  // top of the holder's branch. A tip held by an interior joint of an end branch whose bones
  // pass within that reach of it moves nothing (the tube of a loop cut in two).
  double tip_persistence = 0.1;
  double tip_cover = 0.3;
  double tip_cover_cap = 0.3;
  double tip_cap = 0.03;
  // 0: off. Else a tip stands at the centre of its top (GeodesicTipsOptions::plateau, in
  // diagonals) for all of the above: on a broad end (the filled bust's neck cap) the
  // maximum itself moved 0.09 diagonals after one Loop subdivision.
  double tip_plateau = 0.0;
  // 0: off. Else a weak fine tip (at least this persistence, in diagonals, but below
  // tip_persistence) within weak_tip_reach of a leaf, and nearer that leaf than any other,
  // pulls it to its cap (tip_cap, stepped inside) when the leaf is farther than
  // weak_tip_cover from that cap; of several, the most persistent. A knuckle's leaf, whose end
  // branch's region is too small for a stable cap (the fist's: 10 surface vertices as read).
  // Needs fine tips (fit_to_mesh); runs after the twigs are dropped.
  double weak_tip_persistence = 0.0;
  double weak_tip_reach = 0.05;
  double weak_tip_cover = 0.01;
  // ...and that branch then has at least this many joints between its top and its leaf,
  // spread along the surface path from the tip to the top, each at its cross-section's middle.
  int tip_chain_joints = 2;
  // Fine tips (fit_to_mesh's fine_tips): each of the mesh's own tips claims its nearest one
  // (one end may peak at another vertex on each surface: a bust's crown, or a horn); an
  // unclaimed one of finite persistence farther than this (diagonals) from every own tip is
  // added to them.
  double fine_tip_apart = 0.05;
  // 0: off. Else each end branch's interior joints are replaced by joints at the centroids
  // of the surface bands of the geodesic distance from its leaf, at chain_spacing,
  // 2 chain_spacing, ... diagonals of it (intrinsic, so alike for any sampling of the
  // surface), the last at least chain_top_gap spacings short of the branch's top. A
  // shortest path from the leaf through the top's other subtrees is taken again outside them.
  double chain_spacing = 0.0;
  double chain_top_gap = 0.1;
  // The band chains' geodesic distance by fast marching (core/fast_marching) instead of
  // Dijkstra along edges: edge paths run a few percent long, by an amount that differs
  // between samplings of the same surface (knot1: 5% after one Loop subdivision).
  bool chain_fast_marching = false;
  // 0: off (needs chain_fast_marching). Else a leaf at a loop's cut (its mesh region borders
  // another leaf's, the tree's path between the two at least this many times the larger of
  // their region radii: around the loop, not across a junction) measures its band chain's
  // distance from its cross-section through the leaf, normal to its first bone, the loop's
  // other side walled off: from one vertex on the tube's side the bands wrap round the cut,
  // and the chain's last joints bunch by the leaf on one sampling and leave a gap on another.
  // Such a chain's joints are spread evenly over its length, not at fixed steps.
  double chain_cut_radii = 0.0;
  // A band chain ends at the surface vertex nearest the branch's top, or (when > 0) among the
  // vertices within chain_top_radii times that distance of the top, at the one whose
  // geodesic distance from the leaf is nearest the area-weighted mean of theirs: the nearest
  // vertex of a junction inside a thick torso flips between its front and back.
  double chain_top_radii = 1.75;
  // 0: off. Else two junctions (joints with two or more children) joined by an inner branch
  // shorter than this many times the larger of their region radii (the area-weighted mean
  // distance of a joint's mesh region to it) become one joint at their mean position.
  // Measured (length / radius): man's shoulder junctions 0.87, homer's 0.70, elephant's head
  // junctions 1.01-1.14, camel's 1.16 and more.
  double junction_merge_radii = 0.0;
  // 0: off. Else each junction (a joint of three or more bones) moves to the mean, over its
  // branches, of the centroid of the surface band (this wide, in diagonals) at the saddle of
  // the geodesic distance from the branch's leaf nearest the junction: where the front from
  // that leaf first separates the leaves of two other branches. Intrinsic, so alike for any
  // sampling of the surface, unlike where contraction and surgery left the junction.
  double junction_saddle_width = 0.0;
  // With junction_saddle_width: a branch's saddle band is the mean over its leaves whose
  // length along the bones from the junction is at most (1 + this) times its nearest leaf's
  // (0: the nearest only). Which of two about as near leaves is nearest (left and right feet,
  // cow's tail and a hind foot) flips with the sampling, and their saddles lie apart: the
  // saddle band of cow's spine branch at its shoulder junction is 0.13 further forward from
  // the tail than from a hind foot, and the junction moved 0.03 after subdivision.
  double junction_leaf_tie = 0.0;
  // With junction_saddle_width: a branch's saddle band also averages in its leaves whose
  // straight distance from the junction is at most (1 + this) times the least of theirs
  // (0: off). Lengths along the bones depend on how the joint tree sampled a limb: from
  // cow's shoulder its tail (a few long bones as read, along its curl after one Loop
  // subdivision) is 0.575 then 0.837 away, the hind feet 0.659 then 0.621, so the spine
  // branch's nearest leaf flipped and the junction moved 0.035. Straight, the tail is 0.473 /
  // 0.476 and the feet 0.427-0.439 away: at 0.25 all three count at both samplings.
  double junction_straight_tie = 0.0;
  // 0: off. Else, with junction_saddle_width, a junction whose patch has at least this area
  // (diagonals squared) moves to the patch's area centroid instead of its bands' mean, when
  // that is inside. The patch: the surface within every branch's saddle distance of that
  // branch's nearest leaf, grown from the vertex nearest the bands' mean. A blob with limbs
  // (a fist) has a large one, and its bands lie far out on its sides, winding between the
  // folded fingers: the fist's bands moved 0.08 diagonals after one Loop subdivision, its
  // patch's centroid 0.016. Measured: the fist's patch 0.177-0.185; of the other meshes'
  // junctions, homer's chest has the largest, 0.088-0.095; a torso's is small and lopsided.
  double junction_patch_area = 0.0;
  // 0: off. Else a band chain ends at the band (scanned in quarter spacings) whose centroid
  // comes nearest the branch's top joint, with a joint there when that centroid is farther
  // than this many spacings from the top (a hip beside a pelvis junction): the last joint
  // then comes and goes with the sampling next to that one, not next to the junction.
  double chain_top_anchor = 0.0;
  // With chain_spacing > 0: the interior joints of each inner branch (junction to junction)
  // are replaced by joints along its bones at chain_spacing, 2 chain_spacing, ... diagonals
  // from its upper junction (the one towards the root), the last at least inner_end_gap
  // spacings short of the lower one: the joint that comes and goes with the branch's length
  // does so next to a junction, not halfway along as with an even spread.
  bool inner_resample = false;
  double inner_end_gap = 0.3;
  // 0: off. Else each joint placed by inner_resample moves to the area centroid of the
  // mesh's cross-section through it (the plane normal to the branch over a spacing either
  // side; of the loops it cuts, the innermost around the joint) when that is inside and
  // within this reach (diagonals): the joint tree's polyline keeps a bend where it deviates
  // more than bend_radii, so a spine bends on one sampling and not on another (cow: 0.047).
  double inner_section_reach = 0.0;
  // 0: off. Else, after the leaves move to their tips, an end branch shorter than this
  // (diagonals, along its bones up to its junction) whose leaf has no geodesic tip of at
  // least twig_tip_persistence within twig_tip_reach is dropped, but the last branch of its
  // junction: a twig surgery left on a broad part (a rump, the side of a head) that comes
  // and goes with the sampling. The tips are the fine tips when given (they keep thin ends
  // that the remeshed proxy flattens), else those of V. A tip counts only for the leaves
  // nearest to it (a horn's tip does not keep a twig beside the horn). Measured on the
  // input meshes: camel's rump twig has no tip of 0.02; the elephant's feet 0.054, cow's
  // ears 0.044-0.059.
  double twig_length = 0.0;
  double twig_tip_persistence = 0.045;
  double twig_tip_reach = 0.09;
  // 0: off. Else a joint added where a bone leaves the mesh must lie within this many bone
  // lengths of the bone's point farthest out (the cross-section middle found from the
  // surface can be far off the bone: from a crotch it is up in the pelvis).
  double split_reach = 0.0;
  // keep_inside_input: the depth (diagonals) joints are moved to below the input surface.
  double input_margin = 0.002;
};

// Checks the options that the pipeline's modes set; throws Error(invalid_options) naming
// the bad one: chain_spacing 0 or 0.01..1, junction_merge_radii 0 or 0.1..5,
// junction_saddle_width 0 or 0.001..0.1, chain_top_anchor 0..2, split_reach 0 or 0.1..10,
// min_bone 0.0001..0.05, medial_reach 0 or 0.01..1, tip_plateau 0 or 0.001..0.1,
// inner_end_gap 0..1, inner_section_reach 0 or 0.01..1, twig_length 0 or 0.01..1,
// twig_tip_persistence 0.001..1, twig_tip_reach 0.001..1, chain_cut_radii 0 or 1..100 (with
// chain_fast_marching), junction_leaf_tie 0..0.5, flat_cut_span 0 or 0.1..10,
// flat_cut_normal_dot 0.5..0.999, flat_cut_rms 0.001..0.5, flat_cut_min_radius 0..1,
// junction_patch_area 0 or 0.001..1, weak_tip_persistence 0 or 0.001..1, weak_tip_reach
// 0.001..1, weak_tip_cover 0..1, junction_straight_tie 0..1, split_graze_samples
// 0..bone_samples.
void validate(const FitOptions& options);

// A geodesic tip of a finer sampling of the same surface (the decimation a remeshed proxy
// was made from), in the coordinates of V.
struct FineTip {
  Eigen::Vector3d position;
  double persistence;
};

// A leaf at the cut of a fused appendage (the joint tree's FusedEnd): its tip is grown into
// a limb, so it has no geodesic tip and twig_length does not drop it, and its band chain is
// measured from the nearest vertex outside `walled` (#V, nonzero: the regions beyond the
// fusion) with those vertices blocked.
struct FusedLeaf {
  int joint = -1;
  std::vector<char> walled;
};

// @param[in]     V  #V by 3 mesh positions (the coordinates of the skeleton)
// @param[in]     F  #F by 3 triangles, outward oriented
// @param[in]     inside  winding number of (V, F)
// @param[in,out] vertex_joint  #V: the joint whose region each vertex belongs to;
//                renumbered with the joints
// @param[in,out] skeleton  positions moved, joints added or merged; reordered (parents first) and
//                renamed with the joint tree's scheme ("root", "limb_<b>_<k>", "limb_<b>_end")
// @param[in]     fine_tips  tips the remeshing may have flattened (see fine_tip_apart), taken
//                at their nearest vertex of V, after V's own
// @param[in]     fused  leaves at fused appendages' cuts (joints of the skeleton as given)
void fit_to_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const WindingNumber& inside,
                 Eigen::VectorXi& vertex_joint, Skeleton& skeleton, const FitOptions& options = {},
                 const std::vector<FineTip>& fine_tips = {},
                 const std::vector<FusedLeaf>& fused = {});

// The fit runs on the decimated proxy; this checks the skeleton against the input surface
// (the input vertex nearest to a point and that vertex's normal, through a uniform grid).
// A joint outside the input, or closer to it than input_margin, moves inwards along that
// normal to input_margin depth; a bone whose samples leave the input by less than `margin`
// gets a joint at its shallowest sample, moved in likewise, when that reduces the samples
// outside and leaves no bone shorter than min_bone (up to
// max_split_depth levels, never beyond max_joints). Moves are kept only where the proxy's
// winding number `inside` still holds the point. Last, a leaf whose bone has more than half
// its samples outside the input (placed in a part of the proxy the input lacks, such as a
// tail the remeshing flattened) merges into its parent. O(#V + #F + samples).
// @param[in]     V  #V by 3 input positions (the coordinates of the skeleton)
// @param[in]     F  #F by 3 triangles, outward oriented
// @param[in,out] vertex_joint  renumbered when joints are added
// @return the number of joints moved, added or merged
int keep_inside_input(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                      const WindingNumber& inside, Eigen::VectorXi& vertex_joint,
                      Skeleton& skeleton, const FitOptions& options = {});

// Orders the joints parents first (branches from the root outwards, the longer subtree
// first) and names them "root", "limb_<b>_<k>", "limb_<b>_end".
// @return old index -> new index
std::vector<int> order_and_name(Skeleton& skeleton);

}  // namespace meshrig
