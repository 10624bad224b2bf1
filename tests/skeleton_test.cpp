// Skeleton extraction: stage invariants, the joint-tree quality list of issue 3 on the
// shared closed meshes, invariance to size and resolution, determinism, the rig command.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/closest_point.h"
#include "core/contraction.h"
#include "core/decimate.h"
#include "core/error.h"
#include "core/exports.h"
#include "core/fit.h"
#include "core/intake.h"
#include "core/joint_tree.h"
#include "core/laplacian.h"
#include "core/pipeline.h"
#include "core/subdivide.h"
#include "core/surgery.h"
#include "core/winding_number.h"
#include "tests/mesh_util.h"
#include "tests/skeleton_expect.h"
#include "tests/test_util.h"

using namespace meshrig;

namespace {

Mesh load(const std::string& name) {
  return read_mesh_file(test::mesh_path(name).string());
}

Mesh load_closed(const std::string& name) {
  return quality::closed(name, load(name));
}

using quality::diagonal;
using quality::expect_tree;
using quality::leaves;

// A synthetic curve skeleton for the joint tree: node positions, their region radii and
// areas, and edges (either order). No mesh: no vertex maps to a node.
struct SyntheticCurve {
  CurveSkeleton curve;
  NodeStats stats;
};

SyntheticCurve synthetic_curve(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& r,
                               const std::vector<double>& area,
                               const std::vector<std::pair<int, int>>& edges) {
  const int n = int(p.size());
  SyntheticCurve c;
  c.curve.nodes.resize(n, 3);
  c.stats.area.resize(n);
  c.stats.radius.resize(n);
  c.stats.points.resize(n);
  for (int i = 0; i < n; ++i) {
    c.curve.nodes.row(i) = p[i].transpose();
    c.stats.radius[i] = r[i];
    c.stats.area[i] = area[i];
  }
  for (auto [a, b] : edges) c.curve.edges.push_back({std::min(a, b), std::max(a, b)});
  std::sort(c.curve.edges.begin(), c.curve.edges.end());
  c.curve.vertex_node = Eigen::VectorXi::Zero(0);
  return c;
}

// The mesh with its vertices jittered by `diagonals` of its bounding-box diagonal
// (quality::jitter: the same offsets every run).
Mesh jittered(const Mesh& m, double diagonals) {
  Mesh j = m;
  quality::jitter(j.V, diagonals * diagonal(m.V));
  return j;
}

// Rig results are cached per mesh: several tests look at the same skeleton.
const RigResult& rig_of(const std::string& name) {
  static std::map<std::string, RigResult> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  RigOptions o;
  o.compute_weights = false;
  return cache[name] = rig_mesh(load(name), o);
}

const char* kCharacters[] = {"hand.off", "man.off", "homer.off", "elephant.off", "camel.off"};

// The named-extremity check on a shared mesh and its (cached) skeleton.
void expect_extremities(const std::string& name) {
  quality::expect_extremities(name, load(name), rig_of(name).skeleton);
}

}  // namespace

// ---- stages ----

TEST(Laplacian, RowsSumToZeroAndSymmetricOnClosedMeshes) {
  for (const char* name : {"hand.off", "knot1.off", "elephant.off"}) {
    Mesh m = load(name);
    Eigen::SparseMatrix<double> L;
    cotangent_laplacian(m.V, m.F, L);
    EXPECT_LT((L * Eigen::VectorXd::Ones(L.rows())).norm(), 1e-9) << name;
    Eigen::SparseMatrix<double> D = L - Eigen::SparseMatrix<double>(L.transpose());
    EXPECT_LT(D.norm(), 1e-9 * L.norm()) << name;
    // Diagonal <= 0 (weights sum positive) everywhere.
    for (int i = 0; i < L.rows(); ++i) EXPECT_LE(L.coeff(i, i), 0.0);
  }
}

TEST(Laplacian, DegenerateTrianglesGiveFiniteRows) {
  // A tetrahedron with one vertex moved onto an edge's line: a zero-area face.
  Eigen::MatrixXd V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0;
  Eigen::MatrixXi F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  Eigen::SparseMatrix<double> L;
  cotangent_laplacian(V, F, L);
  EXPECT_TRUE(Eigen::MatrixXd(L).allFinite());
  EXPECT_LT((L * Eigen::VectorXd::Ones(4)).norm(), 1e-12);
}

TEST(Decimate, KeepsClosedManifoldAndMapsEveryVertex) {
  Mesh m = load("man.off");
  Eigen::MatrixXd DV;
  Eigen::MatrixXi DF;
  Eigen::VectorXi map;
  DecimateOptions o;
  o.target_vertices = 2000;
  decimate(m.V, m.F, DV, DF, map, o);
  EXPECT_EQ(DV.rows(), 2000);
  EXPECT_EQ(map.size(), m.V.rows());
  EXPECT_GE(map.minCoeff(), 0);
  EXPECT_LT(map.maxCoeff(), DV.rows());
  Mesh d;
  d.V = d.input_V = DV;
  d.F = d.input_F = DF;
  d.input_to_welded = Eigen::VectorXi::LinSpaced(DV.rows(), 0, int(DV.rows()) - 1);
  Diagnostics dg = diagnose(d);
  EXPECT_TRUE(dg.closed_manifold());
  EXPECT_EQ(dg.components, 1u);
  ASSERT_EQ(dg.genus.size(), 1u);
  EXPECT_EQ(dg.genus[0], 0);
  // Volume kept within a few percent.
  EXPECT_NEAR(signed_volume(DV, DF) / signed_volume(m.V, m.F), 1.0, 0.03);
}

// Joints that the input surface sees outside (or too near) move inwards; deep ones stay.
TEST(Fit, KeepInsideInputMovesOnlyJointsAtTheSurface) {
  Eigen::MatrixXd V0, V;
  Eigen::MatrixXi F0, F;
  test::octahedron(V0, F0);
  loop_subdivide(V0, F0, SubdivideOptions{3}, V, F);
  const double diag = diagonal(V);
  WindingNumber wn(V, F);
  Skeleton s;
  s.joints.push_back({"root", -1, Eigen::Vector3d::Zero()});
  // A surface vertex, pushed out by 0.001 diagonals along its direction from the centre.
  Eigen::Vector3d top = V.row(0).transpose();
  s.joints.push_back({"out", 0, top + 0.001 * diag * top.normalized()});
  EXPECT_LE(std::abs(wn(s.joints[1].position)), 0.5);
  Eigen::VectorXi vj = Eigen::VectorXi::Zero(V.rows());
  FitOptions o;
  o.input_margin = 0.002;
  EXPECT_EQ(keep_inside_input(V, F, wn, vj, s, o), 1);
  EXPECT_EQ(s.joints[0].position, Eigen::Vector3d::Zero());
  EXPECT_GT(std::abs(wn(s.joints[1].position)), 0.5);
  const double depth = top.norm() - s.joints[1].position.norm();
  EXPECT_GT(depth, 0.0015 * diag);
  EXPECT_LT(depth, 0.01 * diag);
  o.input_margin = 0.001;
  EXPECT_EQ(keep_inside_input(V, F, wn, vj, s, o), 0);  // deeper than that margin: stays
}

TEST(Contraction, ShrinksAreaAndVolume) {
  Mesh m = load("elephant.off");
  Eigen::MatrixXd C;
  ContractionStats st;
  contract(m.V, m.F, C, {}, {}, &st);
  EXPECT_GE(st.iterations, 2);
  EXPECT_LT(st.area_ratio, 0.3);
  EXPECT_LT(st.volume_ratio, 0.05);
  EXPECT_TRUE(C.allFinite());
}

// The contraction of man's proxy and of the same proxy with every coordinate moved by up to
// 5e-6 diagonals, with and without the fixed Laplacian: the largest vertex displacement
// between the two results (diagonals of the proxy).
double contraction_jitter_response(ContractionLaplacian laplacian, ContractionStats* stats) {
  Mesh m = load("man.off");
  Eigen::MatrixXd V = (m.V.rowwise() - m.V.colwise().minCoeff()) / diagonal(m.V), PV, PJ;
  Eigen::MatrixXi PF;
  Eigen::VectorXi map;
  decimate(V, m.F, PV, PF, map);
  PJ = PV;
  quality::jitter(PJ, 1e-5);
  ContractionOptions o;
  o.laplacian = laplacian;
  Eigen::MatrixXd A, B;
  contract(PV, PF, A, o, {}, stats);
  contract(PJ, PF, B, o);
  return (A - B).rowwise().norm().maxCoeff() / diagonal(PV);
}

// Measured: 4.4e-2 with the cotangent Laplacian recomputed every iteration (the default),
// 1.1e-5 with it fixed, 1.5e-5 with the intrinsic Delaunay one; with a fixed L the area
// only shrinks, so no iteration is dropped; the intrinsic one contracts further.
TEST(Contraction, FixedAndIntrinsicDelaunayLaplaciansAreWellConditioned) {
  ContractionStats fixed, idt, cot;
  const double f = contraction_jitter_response(ContractionLaplacian::fixed, &fixed);
  EXPECT_LT(f, 1e-3);
  EXPECT_FALSE(fixed.reverted);
  EXPECT_LT(fixed.volume_ratio, 1e-3);
  const double i = contraction_jitter_response(ContractionLaplacian::intrinsic_delaunay, &idt);
  EXPECT_LT(i, 1e-3);
  const double c = contraction_jitter_response(ContractionLaplacian::cotangent, &cot);
  EXPECT_LT(idt.area_ratio, 0.5 * cot.area_ratio);
  std::printf(
      "jitter response: cotangent %.2e, fixed %.2e, intrinsic Delaunay %.2e; area ratio: "
      "cotangent %.3f, intrinsic Delaunay %.3f\n",
      c, f, i, cot.area_ratio, idt.area_ratio);
}

// On meshes with slivers (man's QEM proxy, contracted once) the intrinsic Delaunay
// Laplacian has no negative edge weight, rows summing to zero, and is symmetric; on an
// already Delaunay mesh (a regular octahedron) it is the cotangent Laplacian.
TEST(Laplacian, IntrinsicDelaunayHasNonNegativeWeights) {
  Mesh m = load("man.off");
  Eigen::MatrixXd V = m.V / diagonal(m.V), PV, C;
  Eigen::MatrixXi PF;
  Eigen::VectorXi map;
  decimate(V, m.F, PV, PF, map);
  ContractionOptions one;
  one.max_iterations = 1;
  contract(PV, PF, C, one);
  Eigen::SparseMatrix<double> L, Lc;
  cotangent_laplacian(C, PF, Lc);
  int negative_cot = 0;
  for (int k = 0; k < Lc.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(Lc, k); it; ++it)
      negative_cot += it.row() != it.col() && it.value() < 0;
  EXPECT_GT(negative_cot, 0);  // the premise: the contracted mesh has obtuse pairs
  EXPECT_GT(intrinsic_delaunay_laplacian(C, PF, L), 0);
  double worst_row = 0;
  int negative = 0;
  for (int k = 0; k < L.outerSize(); ++k) {
    double sum = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it) {
      sum += it.value();
      negative += it.row() != it.col() && it.value() < -1e-9;
    }
    worst_row = std::max(worst_row, std::abs(sum));
  }
  EXPECT_EQ(negative, 0);
  EXPECT_LT(worst_row, 1e-9);
  EXPECT_LT((Eigen::SparseMatrix<double>(L.transpose()) - L).norm(), 1e-9);

  Eigen::MatrixXd OV;
  Eigen::MatrixXi OF;
  test::octahedron(OV, OF);
  cotangent_laplacian(OV, OF, Lc);
  EXPECT_EQ(intrinsic_delaunay_laplacian(OV, OF, L), 0);
  EXPECT_LT((Eigen::MatrixXd(L) - Eigen::MatrixXd(Lc)).norm(), 1e-12);
}

// ---- the joint tree on every character ----

// hand.off (a fist) has 8: its curve skeleton has 6 nodes, and its long twigs are kept
// by prune_keep_length (4 joints before).
TEST(Skeleton, OneTreeWithEightToEightyJoints) {
  for (const char* name : kCharacters) {
    const Skeleton& s = rig_of(name).skeleton;
    SCOPED_TRACE(name);
    expect_tree(s);
    EXPECT_GE(s.joints.size(), 8u);
    EXPECT_LE(s.joints.size(), 80u);
  }
}

TEST(Skeleton, JointsAndBonesLieInsideTheMesh) {
  for (const char* name : kCharacters) {
    SCOPED_TRACE(name);
    Mesh m = load(name);
    quality::expect_inside(m.V, m.F, rig_of(name).skeleton);
  }
}

// Per joint: its bone count (children, and the parent); 3 or more: a junction.
std::vector<int> bone_degrees(const Skeleton& s) {
  std::vector<int> degree(s.joints.size(), 0);
  for (size_t j = 0; j < s.joints.size(); ++j)
    if (s.joints[j].parent >= 0) ++degree[j], ++degree[s.joints[j].parent];
  return degree;
}

// Every joint with one child lies within one bone length (parent to child) of the segment
// from its parent to its child: a joint added where a bone leaves the mesh stays by the bone
// (FitOptions::split_reach; from homer's crotch the cross-section middle was up in the
// pelvis, 0.08 diagonals off a 0.045 segment).
void expect_no_zigzag(const Skeleton& s) {
  std::vector<int> child(s.joints.size(), -1), count(s.joints.size(), 0);
  for (size_t j = 0; j < s.joints.size(); ++j)
    if (s.joints[j].parent >= 0) child[s.joints[j].parent] = int(j), ++count[s.joints[j].parent];
  for (size_t j = 0; j < s.joints.size(); ++j) {
    if (count[j] != 1 || s.joints[j].parent < 0) continue;
    const Eigen::Vector3d a = s.joints[s.joints[j].parent].position,
                          b = s.joints[child[j]].position;
    const Eigen::Vector3d p = s.joints[j].position, d = b - a;
    const double t =
        d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    EXPECT_LE((p - a - t * d).norm(), d.norm()) << s.joints[j].name;
  }
}

// The stable mode's min_bone (0.015 diagonals): band joints by the joint above or the leaf
// are left out and no split makes a shorter bone (the fist's thumb chain had three joints
// within 0.006 of each other, man's shoulder four within 0.015).
void expect_bones_longer(const Skeleton& s, const Mesh& m, double diagonals) {
  const double diag = diagonal(m.V);
  for (const auto& J : s.joints) {
    if (J.parent >= 0) {
      EXPECT_GE((J.position - s.joints[J.parent].position).norm(), diagonals * diag) << J.name;
    }
  }
}

// hand.off is a fist: its thumb leaf used to be 0.200 diagonals from the tip (the thumb
// branch's region also holds part of the fist); FitOptions::tip_persistence pulls it to
// the thumb's geodesic tip (0.039).
TEST(Skeleton, LeafJointAtEveryNamedExtremity) {
  for (const char* name : {"hand.off", "man.off", "homer.off", "camel.off"})
    expect_extremities(name);
}

// Elephant's tail is a ring: it leaves the rump and its tip is grown into the thigh, so its
// skeleton cycle is short (6.0 local radii) and was dropped like a loop inside a limb (the
// nearest leaf 0.122 diagonals off). As a fused appendage (JointTreeOptions::fusion_radii:
// its arc's mean radius is 0.32 of the cycle's other nodes') it stays one chain, cut at the
// thigh: the tail's leaf is 0.019 from the named point, the four feet and the trunk
// 0.003-0.019.
TEST(Skeleton, ElephantLeafAtEveryNamedExtremity) {
  expect_extremities("elephant.off");
}

// The qem extraction (the default until session 7) finds all the named extremities,
// elephant's tail too (its skeleton cycle there is 19.8 local radii long: cut, not dropped).
TEST(Skeleton, QemExtractionLeafAtEveryNamedExtremity) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "qem");
  for (const char* name : {"hand.off", "man.off", "homer.off", "camel.off", "elephant.off"}) {
    const Mesh m = load(name);
    quality::expect_extremities(name, m, rig_mesh(m, o).skeleton);
  }
}

// Zero-length bones cannot be oriented (Blender drops them on import): joints moved to the
// same cross-section middle used to coincide (man 2, elephant 3, camel 2, knot1 2).
TEST(Skeleton, EveryBoneHasLength) {
  for (const char* name :
       {"hand.off", "man.off", "homer.off", "elephant.off", "camel.off", "knot1.off"}) {
    SCOPED_TRACE(name);
    const double diag = diagonal(load(name).V);
    const Skeleton& s = rig_of(name).skeleton;
    for (size_t j = 1; j < s.joints.size(); ++j)
      EXPECT_GE((s.joints[j].position - s.joints[s.joints[j].parent].position).norm(), 0.001 * diag)
          << s.joints[j].name;
  }
}

// A mesh and its Loop subdivision rigged with `o`: the leaf counts, and how far apart the
// leaves, all joints and the roots are (diagonals of the mesh).
struct Apart {
  size_t leaves_read, leaves_subdivided;
  double leaves, joints, root;
};
Apart apart_after_subdivision(const Mesh& m, const Mesh& sub, const RigOptions& o) {
  const Skeleton a = rig_mesh(m, o).skeleton, b = rig_mesh(sub, o).skeleton;
  const double diag = diagonal(m.V);
  std::vector<int> la = leaves(a), lb = leaves(b);
  return {la.size(), lb.size(),
          quality::hausdorff(quality::positions(a, &la), quality::positions(b, &lb)) / diag,
          quality::hausdorff(quality::positions(a), quality::positions(b)) / diag,
          (a.joints[0].position - b.joints[0].position).norm() / diag};
}

// Issue 3's resolution rule: the same leaf count, leaves and joints within 0.03 diagonals.
void expect_resolution_rule(const Apart& now) {
  EXPECT_EQ(now.leaves_read, now.leaves_subdivided);
  EXPECT_LT(now.leaves, 0.03);
  EXPECT_LT(now.joints, 0.03);
}

// Issue 3's resolution rule at the defaults, on homer, cactus and femur. On homer it failed
// with the qem extraction (the default until session 7): 5 leaves instead of 6 after one
// Loop subdivision (a second leaf at one hand), leaves 0.095 and joints 0.125 diagonals
// apart, since the curve skeleton's junctions and root differ between the two QEM proxies.
// With the stable extraction: the same 5 leaves, leaves 0.021 and joints 0.021 apart (man
// and elephant: StableExtractionKeepsLeavesUnderSubdivision). Cactus (0.015) and femur
// (0.022) pass since session 8's band chains count from the leaf: spread evenly between
// leaf and top, a junction moving 0.02 moved the whole chain (0.032 and 0.040). Dino
// (0.028) passes since session 9's junctions at their saddle bands, chain tops at the band
// nearest the junction and resampled inner branches (0.050 before: its chest junction moved
// 0.046, an inner branch's joint came and went).
// The filled mannequin-devil bust meets it since session 10: with FitOptions::tip_plateau 0
// it loses a leaf on its neck cap (4 -> 3), and with inner branches spread evenly (the
// session 9 rule) its neck joints move 0.033. Bull meets it since session 12 (leaves 0.006,
// joints 0.023): its tipless genital twig is dropped (FitOptions::twig_length; 8 -> 9 leaves
// before), a band chain on its thin curved horn keeps a centroid that is inside but within
// the margin (the straight line it fell back to was 0.07 off), and the band chain of a leg
// whose top's nearest vertex lies in another branch's region ends at the nearest vertex
// its paths reach (it had no band chain). The fist and cow meet it since session 18
// (FistResolutionIndependentByItsPatchAndWeakTip, CowResolutionIndependentByStraightTiesAnd-
// GrazingBones); with man, camel, elephant (StableExtractionKeepsLeavesUnderSubdivision) and
// knot1 (GenusOneKnotCutStaysPutUnderSubdivision), that is every closed mesh.
TEST(Skeleton, ResolutionIndependentUnderLoopSubdivision) {
  RigOptions o;
  o.compute_weights = false;
  for (const char* name : {"homer.off", "cactus.off", "femur.off", "dino.off",
                           "mannequin-devil.off", "bull.off", "hand.off", "cow.off"}) {
    SCOPED_TRACE(name);
    const Mesh m = load_closed(name);
    expect_resolution_rule(apart_after_subdivision(m, quality::subdivided(m, 1), o));
  }
}

// validate refuses each of `values` for the fit option `field`.
void expect_fit_refused(double FitOptions::*field, std::initializer_list<double> values) {
  for (double x : values) {
    RigOptions bad;
    bad.fit.*field = x;
    EXPECT_THROW(validate(bad), Error) << x;
  }
}

// FitOptions::junction_saddle_width (stable mode): a junction sits at the mean of its
// branches' saddle bands of the geodesic distance from their leaves, not where contraction
// left it, so after one Loop subdivision each junction (three or more bones) has one of the
// same degree within 0.02 diagonals (measured: man 0.015, elephant 0.009, dino and homer
// 0.006, cactus 0.003; with the rule off this fails on dino, 0.046, and cactus, 0.034).
TEST(Skeleton, JunctionsAtTheirSaddlesUnderSubdivision) {
  RigOptions o;
  o.compute_weights = false;
  auto junctions = [](const Skeleton& s) {
    const std::vector<int> degree = bone_degrees(s);
    std::vector<std::pair<int, Eigen::Vector3d>> out;
    for (size_t j = 0; j < s.joints.size(); ++j)
      if (degree[j] >= 3) out.push_back({degree[j], s.joints[j].position});
    return out;
  };
  for (const char* name : {"man.off", "homer.off", "elephant.off", "dino.off", "cactus.off"}) {
    SCOPED_TRACE(name);
    const Mesh m = load(name);
    const auto a = junctions(rig_of(name).skeleton);
    const auto b = junctions(rig_mesh(quality::subdivided(m, 1), o).skeleton);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GE(a.size(), 2u);
    for (const auto* side : {&a, &b}) {
      const auto& other = side == &a ? b : a;
      for (const auto& [degree, p] : *side) {
        double nearest = 1e300;
        for (const auto& [d, q] : other)
          if (d == degree) nearest = std::min(nearest, (p - q).norm());
        EXPECT_LT(nearest, 0.02 * diagonal(m.V)) << "a junction of degree " << degree;
      }
    }
  }
  expect_fit_refused(&FitOptions::junction_saddle_width, {-0.01, 0.0005, 0.2});
  expect_fit_refused(&FitOptions::chain_top_anchor, {-1.0, 3.0});
  expect_fit_refused(&FitOptions::tip_plateau, {-0.01, 0.0005, 0.2});
  expect_fit_refused(&FitOptions::inner_end_gap, {-0.1, 1.5});
  expect_fit_refused(&FitOptions::inner_section_reach, {-0.1, 0.005, 2.0});
  expect_fit_refused(&FitOptions::twig_length, {-0.1, 0.005, 2.0});
  expect_fit_refused(&FitOptions::twig_tip_persistence, {0.0, 2.0});
  expect_fit_refused(&FitOptions::twig_tip_reach, {0.0, 2.0});
  expect_fit_refused(&FitOptions::chain_cut_radii, {-1.0, 0.5, 200.0});
  expect_fit_refused(&FitOptions::junction_leaf_tie, {-0.1, 0.6});
}

// FitOptions::junction_leaf_tie (stable mode): a junction's saddle band for a branch is the
// mean over the branch's leaves within 4% of its nearest leaf's length along the bones, not
// the nearest's alone, which flips between about as near leaves. Camel under a 1e-5 jitter:
// all joints within 0.04 diagonals (0.033; 0.053 with the nearest leaf only).
TEST(Skeleton, JunctionSaddlesCountAboutAsNearLeaves) {
  RigOptions o;
  o.compute_weights = false;
  const Mesh m = load("camel.off");
  const Mesh j = jittered(m, 1e-5);
  auto moved = [&](const RigOptions& opt) {
    const Skeleton a = rig_mesh(m, opt).skeleton, b = rig_mesh(j, opt).skeleton;
    return quality::hausdorff(quality::positions(a), quality::positions(b)) / diagonal(m.V);
  };
  EXPECT_LT(moved(o), 0.04);
  RigOptions nearest = o;
  nearest.fit.junction_leaf_tie = 0;
  nearest.fit.junction_straight_tie = 0;
  EXPECT_GT(moved(nearest), 0.04);
}

// A measured alternative (the qem fit with RigOptions::remesh_proxy and the fixed Laplacian):
// on man and homer it meets every quality rule, and man's leaves stay within 0.03
// diagonals after one Loop subdivision (0.019; joints 0.062, the bound is 0.03). On
// elephant and camel it loses the tails and two of elephant's feet, hence not the default.
TEST(Skeleton, RemeshedProxyWithFixedLaplacianOnManAndHomer) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "qem");  // its fit, as measured
  o.remesh_proxy = true;
  o.contraction_laplacian = ContractionLaplacian::fixed;
  Skeleton a;  // man's
  for (const char* name : {"man.off", "homer.off"}) {
    SCOPED_TRACE(name);
    const Mesh m = load(name);
    const Skeleton s = rig_mesh(m, o).skeleton;
    expect_tree(s);
    EXPECT_GE(s.joints.size(), 8u);
    quality::expect_inside(m.V, m.F, s);
    quality::expect_extremities(name, m, s);
    if (std::string(name) == "man.off") a = s;
  }
  const Mesh m = load("man.off");
  const Skeleton b = rig_mesh(quality::subdivided(m, 1), o).skeleton;
  std::vector<int> la = leaves(a), lb = leaves(b);
  EXPECT_EQ(la.size(), lb.size());
  EXPECT_LT(quality::hausdorff(quality::positions(a, &la), quality::positions(b, &lb)),
            0.03 * diagonal(m.V));
}

// The "stable" extraction (set_extraction: remeshed proxy + intrinsic Delaunay Laplacian +
// band chains): one tree of 8-80 joints inside the mesh, with the named extremities of man,
// homer, camel and elephant, and after one Loop subdivision the same number of leaves within 0.03
// diagonals (measured: man 0.008, homer 0.021, camel 0.012, elephant 0.012) and all joints
// within issue 3's 0.03 (man 0.021, homer 0.021, camel 0.028, elephant 0.029). Camel meets
// it since session 12's twig rule (FitOptions::twig_length; 7 -> 6 leaves and joints 0.094
// apart before). Elephant's joints went 0.025 -> 0.037 with that rule (without its two
// tipless head twigs, a head chain's top lay 0.180 along the surface as read and 0.225
// after), and back to 0.029 with the band chains' fast marching
// (FitOptions::chain_fast_marching). Elephant's fused tail has its leaf since session 14
// (JointTreeOptions::fusion_radii): 7 -> 8 leaves at both resolutions, leaves 0.012 apart,
// joints still 0.029.
TEST(Skeleton, StableExtractionKeepsLeavesUnderSubdivision) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "stable");
  for (const char* name : {"man.off", "homer.off", "camel.off", "elephant.off"}) {
    SCOPED_TRACE(name);
    const Mesh m = load(name);
    const Skeleton a = rig_mesh(m, o).skeleton;
    expect_tree(a);
    EXPECT_GE(a.joints.size(), 8u);
    EXPECT_LE(a.joints.size(), 80u);
    quality::expect_inside(m.V, m.F, a);
    quality::expect_extremities(name, m, a);
    const Skeleton b = rig_mesh(quality::subdivided(m, 1), o).skeleton;
    std::vector<int> la = leaves(a), lb = leaves(b);
    EXPECT_EQ(la.size(), lb.size());
    EXPECT_LT(quality::hausdorff(quality::positions(a, &la), quality::positions(b, &lb)),
              0.03 * diagonal(m.V));
    EXPECT_LT(quality::hausdorff(quality::positions(a), quality::positions(b)),
              0.03 * diagonal(m.V));
    for (const Skeleton* s : {&a, &b}) expect_no_zigzag(*s), expect_bones_longer(*s, m, 0.015);
  }
  EXPECT_THROW(set_extraction(o, "fast"), Error);
  for (double bad : {0.0, 0.1}) {
    RigOptions q = o;
    q.fit.min_bone = bad;
    EXPECT_THROW(validate(q), Error);
  }
  for (auto bad : {&FitOptions::chain_spacing, &FitOptions::junction_merge_radii,
                   &FitOptions::split_reach, &FitOptions::medial_reach}) {
    RigOptions q = o;
    q.fit.*bad = 0.001;
    EXPECT_THROW(validate(q), Error);
    q.fit.*bad = 100;
    EXPECT_THROW(validate(q), Error);
  }
}

// The fist in the stable mode: its thumb leaf was 0.079 diagonals from the tip, since the
// straight way from the leaf (on a knuckle) to the thumb's cap leaves the mesh; the leaf
// now jumps to the cap (0.031), and the skeleton stays inside.
TEST(Skeleton, StableExtractionFindsTheThumb) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "stable");
  const Mesh m = load("hand.off");
  const Skeleton s = rig_mesh(m, o).skeleton;
  expect_tree(s);
  EXPECT_GE(s.joints.size(), 8u);
  EXPECT_LE(s.joints.size(), 80u);
  quality::expect_inside(m.V, m.F, s);
  quality::expect_extremities("hand.off", m, s);
  expect_bones_longer(s, m, 0.015);
  expect_bones_longer(rig_mesh(quality::subdivided(m, 1), o).skeleton, m, 0.015);
}

// Camel in the stable mode, as read and after one Loop subdivision: the four feet, the
// head and the tail have their leaves, and no more than a few others. The subdivided hind
// foot leaf was 0.098 diagonals off: not inside by the margin, it moved to the middle of the
// chord from the sole, up the leg; a leaf now steps in along the normal instead (0.008).
// The tail: the remeshed proxy flattens it (its geodesic tip there has persistence 0.06,
// 0.082 from the tail), so it is taken from the QEM decimation (RigOptions::fine_tips,
// persistence 0.12); contraction joined its region to a hind leg whose leaf covers the
// foot, so it gets a new end branch from the hip junction (0.022 from the tail). And the
// skeleton is inside: as read 20 of its 836 bone samples were outside (2.4%; the rule is
// 2%), 15 of them on a leaf in the flattened tail, which keep_inside_input now merges into
// its parent (5 of 874 with the new tail branch).
TEST(Skeleton, StableExtractionKeepsCamelsFeetAndTail) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "stable");
  const Mesh m = load("camel.off");
  for (int sub = 0; sub < 2; ++sub) {
    SCOPED_TRACE(sub ? "Loop x1" : "as read");
    const Skeleton s = rig_mesh(sub ? quality::subdivided(m, 1) : m, o).skeleton;
    expect_tree(s);
    quality::expect_inside(m.V, m.F, s);
    quality::expect_extremities("camel.off", m, s);
    // And no leaf beyond the six (TiplessTwigsAreDropped).
    EXPECT_TRUE(
        quality::check_extremities(quality::named_extremities("camel.off", m), s, diagonal(m.V))
            .beyond.empty());
  }
  RigOptions without = o;
  without.fine_tips = false;
  const quality::ExtremityCheck c = quality::check_extremities(
      quality::named_extremities("camel.off", m), rig_mesh(m, without).skeleton, diagonal(m.V));
  for (size_t i = 0; i < c.named.size(); ++i) {
    if (c.named[i].name == "tail") {
      EXPECT_GT(c.nearest_leaf[i], 0.1 * c.diagonal);
    }
  }
}

// FitOptions::twig_length (stable mode): an end branch shorter than 0.16 diagonals with no
// geodesic tip (of the QEM decimation, persistence 0.045) within 0.09 of its leaf is dropped.
// Camel's rump twig (its region's surface has no tip of even 0.02 there) was a leaf as read
// and not after one Loop subdivision (7 -> 6); bull's genital twig came the other way (8 ->
// 9). With the rule both keep their count, camel with exactly its 6 named extremities at
// both resolutions (asserted in StableExtractionKeepsCamelsFeetAndTail).
TEST(Skeleton, TiplessTwigsAreDropped) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "stable");
  const Mesh camel = load("camel.off");
  EXPECT_EQ(leaves(rig_mesh(camel, o).skeleton).size(), 6u);
  RigOptions keep = o;
  keep.fit.twig_length = 0;
  EXPECT_EQ(leaves(rig_mesh(camel, keep).skeleton).size(), 7u);  // the rump's leaf
  const Mesh bull = load("bull.off");
  EXPECT_EQ(leaves(rig_mesh(bull, o).skeleton).size(),
            leaves(rig_mesh(quality::subdivided(bull, 1), o).skeleton).size());
}

// JointTreeOptions::prune_keep_length on a twig's region (JointTree.ShortTwigWhoseRegion-
// ReachesFarIsALimb): under a 1e-4 jitter contraction stopped the fist's knuckle twig short
// (0.095 long, under 1.2 palm radii) and it was pruned: 2 leaves, the leaves 0.279 apart and
// the joints 0.245. Now 3 leaves, the leaves 0.043 apart and the joints 0.043 (0.046 and
// 0.054 before session 18's rules; 0.056 and 0.071 before the wrist leaf went to the cut's
// centre). The root, the junction of wrist,
// thumb and knuckles, moved 0.14-0.19 under every jitter until it went to its patch's
// centroid (FitOptions::junction_patch_area): now 0.016 at 1e-4 (0.003 and 0.009 at 1e-6
// and 1e-5; at 1e-3 the knuckle twig is lost again and the root moves 0.16).
TEST(Skeleton, FistKeepsItsKnucklesUnderJitter) {
  RigOptions o;
  o.compute_weights = false;
  const Mesh m = load("hand.off");
  const Skeleton& a = rig_of("hand.off").skeleton;  // as read, cached
  const Skeleton b = rig_mesh(jittered(m, 1e-4), o).skeleton;
  std::vector<int> la = leaves(a), lb = leaves(b);
  ASSERT_EQ(la.size(), 3u);
  EXPECT_EQ(lb.size(), 3u);
  EXPECT_LT(quality::hausdorff(quality::positions(a, &la), quality::positions(b, &lb)),
            0.06 * diagonal(m.V));
  EXPECT_LT(quality::hausdorff(quality::positions(a), quality::positions(b)),
            0.065 * diagonal(m.V));
  EXPECT_LT((a.joints[0].position - b.joints[0].position).norm(), 0.03 * diagonal(m.V));
}

// FitOptions::junction_patch_area and weak_tip_persistence (stable mode, session 18): the
// fist meets the resolution rule (after one Loop subdivision leaves 0.012 and joints 0.017
// apart; 0.032 and 0.037 before). Its root, the junction of wrist, thumb and knuckles, is a
// blob's: the saddle bands lie far out on the fist's sides and their mean moved 0.037; the
// centroid of the patch between them (0.18 diagonals squared) moves 0.009. Its knuckle leaf
// stood on a cap of 10 surface vertices as read (its end branch's region is small) and at a
// broader cap's centroid after subdivision, 0.032 apart; both now go to the cap of the
// knuckles' weak tip (persistence 0.028). Each rule is needed.
TEST(Skeleton, FistResolutionIndependentByItsPatchAndWeakTip) {
  RigOptions o;
  o.compute_weights = false;
  const Mesh m = load("hand.off");
  const Mesh sub = quality::subdivided(m, 1);
  const Apart now = apart_after_subdivision(m, sub, o);
  expect_resolution_rule(now);
  EXPECT_LT(now.root, 0.02);
  RigOptions no_patch = o;
  no_patch.fit.junction_patch_area = 0;
  EXPECT_GT(apart_after_subdivision(m, sub, no_patch).root, 0.03);
  RigOptions no_weak = o;
  no_weak.fit.weak_tip_persistence = 0;
  EXPECT_GT(apart_after_subdivision(m, sub, no_weak).leaves, 0.03);
  expect_fit_refused(&FitOptions::junction_patch_area, {-0.1, 0.0005, 2.0});
  expect_fit_refused(&FitOptions::weak_tip_persistence, {-0.1, 0.0005, 2.0});
  expect_fit_refused(&FitOptions::weak_tip_reach, {0.0, 2.0});
  expect_fit_refused(&FitOptions::weak_tip_cover, {-0.1, 2.0});
}

// FitOptions::junction_straight_tie and split_graze_samples (stable mode, session 18): cow
// meets the resolution rule (after one Loop subdivision leaves 0.023 and joints 0.023
// apart; 0.036 before). From its shoulder junction the spine branch reaches the tail and
// both hind feet, and the nearest of them along the bones flipped with the sampling (the
// tail as read, the feet after subdivision), so the junction moved 0.035; straight, all
// three are within 25% of the nearest, and count at both. And its hind hock's bones, which
// come within the sample margin of the surface after subdivision only (Loop subdivision
// shrinks it a little), are no longer split there (0.034). Each rule is needed.
TEST(Skeleton, CowResolutionIndependentByStraightTiesAndGrazingBones) {
  RigOptions o;
  o.compute_weights = false;
  const Mesh m = load("cow.off");
  const Mesh sub = quality::subdivided(m, 1);
  const Apart now = apart_after_subdivision(m, sub, o);
  expect_resolution_rule(now);
  RigOptions by_bones = o;
  by_bones.fit.junction_straight_tie = 0;
  EXPECT_GT(apart_after_subdivision(m, sub, by_bones).joints, 0.03);
  RigOptions split = o;
  split.fit.split_graze_samples = 0;
  EXPECT_GT(apart_after_subdivision(m, sub, split).joints, 0.03);
  expect_fit_refused(&FitOptions::junction_straight_tie, {-0.1, 1.5});
  RigOptions bad = o;
  for (int x : {-1, 21}) {
    bad.fit.split_graze_samples = x;
    EXPECT_THROW(validate(bad), Error) << x;
  }
}

// FitOptions::flat_cut_span (stable mode): the fist is cut off flat at the wrist, at a
// slant to its wrist branch. Its wrist leaf went to the centroid of a cap, a crescent at the
// cut's far rim, which moves with the sampling: 0.062 diagonals from the cut's centre as read
// and 0.028 on its other side after one Loop subdivision (the leaves 0.062 apart). It now
// goes to the cut's centroid: 0.010 as read, 0.007 after subdivision.
TEST(Skeleton, FistWristLeafAtTheCutsCentre) {
  RigOptions o;
  o.compute_weights = false;
  const Mesh m = load("hand.off");
  const double diag = diagonal(m.V);
  // The cut, from the input: the faces facing -z (within 18 degrees) in its lowest 5%.
  const double bottom = m.V.col(2).minCoeff();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double area = 0;
  for (int f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const Eigen::Vector3d mid = (a + b + c) / 3;
    if (n.norm() > 0 && n.z() < -0.95 * n.norm() && mid.z() < bottom + 0.05 * diag)
      centre += 0.5 * n.norm() * mid, area += 0.5 * n.norm();
  }
  ASSERT_GT(area, 0.05 * diag * diag);  // a cut about 0.15 diagonals in radius
  centre /= area;
  for (int sub : {0, 1}) {
    SCOPED_TRACE(sub);
    const Skeleton s =
        sub ? rig_mesh(quality::subdivided(m, 1), o).skeleton : rig_of("hand.off").skeleton;
    double nearest = 1e300;
    for (int l : leaves(s)) nearest = std::min(nearest, (s.joints[l].position - centre).norm());
    EXPECT_LT(nearest, 0.02 * diag);
  }
  expect_fit_refused(&FitOptions::flat_cut_span, {-0.1, 0.05, 20.0});
  expect_fit_refused(&FitOptions::flat_cut_normal_dot, {0.4, 1.0});
  expect_fit_refused(&FitOptions::flat_cut_rms, {0.0, 0.6});
  expect_fit_refused(&FitOptions::flat_cut_min_radius, {-0.1, 2.0});
}

// A tip keeps only the twigs whose leaf is nearest to it. After one Loop subdivision cow's
// head got a 0.017-long twig on its -z side, 0.085 from the -z horn's tip (within the twig
// rule's reach of 0.09) but 0.050 from that horn's own leaf, so that tip kept both (10
// leaves; 8 now). Each side of the head has one leaf at its horn, as read and after.
TEST(Skeleton, TipKeepsOnlyItsNearestTwig) {
  RigOptions o;
  o.compute_weights = false;
  const Mesh cow = load("cow.off");
  const Eigen::RowVector3d centre = 0.5 * (cow.V.colwise().minCoeff() + cow.V.colwise().maxCoeff());
  const double diag = diagonal(cow.V);
  for (int sub : {0, 1}) {
    SCOPED_TRACE(sub);
    const Skeleton s = rig_mesh(sub ? quality::subdivided(cow, 1) : cow, o).skeleton;
    int head_minus_z = 0;  // leaves on the head's -z side (the head is at +x, up at +y)
    for (int l : leaves(s)) {
      const Eigen::Vector3d p = (s.joints[l].position - centre.transpose()) / diag;
      if (p.x() > 0.2 && p.y() > 0.15 && p.z() < -0.02) ++head_minus_z;
    }
    EXPECT_EQ(head_minus_z, 1);
  }
}

// The fine tips' persistence by fast marching (session 17): after one Loop subdivision cow's
// +z ear had a twig (0.077 long) whose own tip persisted 0.051 by edge paths, over the twig
// rule's 0.045, while as read the curve skeleton has no ear branch: 8 -> 9 leaves, 0.055
// apart. Marched, the ears persist 0.038-0.041 and the horns 0.055-0.062 at both samplings:
// 8 -> 8, measured 0.023 apart. (Cow still misses the resolution rule on its joints, 0.036:
// the shoulder junction and the hind hock.)
TEST(Skeleton, CowKeepsItsLeavesUnderSubdivision) {
  RigOptions o;
  o.compute_weights = false;
  const Mesh cow = load("cow.off");
  const Skeleton a = rig_mesh(cow, o).skeleton;
  const Skeleton b = rig_mesh(quality::subdivided(cow, 1), o).skeleton;
  std::vector<int> la = leaves(a), lb = leaves(b);
  EXPECT_EQ(la.size(), 8u);
  EXPECT_EQ(lb.size(), 8u);
  EXPECT_LT(quality::hausdorff(quality::positions(a, &la), quality::positions(b, &lb)),
            0.03 * diagonal(cow.V));
}

// FitOptions::medial_reach (stable mode): under a 1e-4 jitter homer's pelvis junction, not
// inside by the margin, went to the middle of the chord from the crotch, 0.15 diagonals up
// the belly (all joints 0.105 apart); it now steps in, and all joints stay within 0.04
// (0.036).
TEST(Skeleton, StableExtractionJunctionStaysUnderJitter) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "stable");  // the default: as rig_of's
  const Mesh m = load("homer.off");
  const Skeleton& a = rig_of("homer.off").skeleton;  // as read, cached
  const Skeleton b = rig_mesh(jittered(m, 1e-4), o).skeleton;
  EXPECT_LT(quality::hausdorff(quality::positions(a), quality::positions(b)), 0.04 * diagonal(m.V));
}

// femur.off is rooted at its lower end, whose geodesic tip lies in the root's region and
// so in no end branch's: that end had no leaf (the nearest 0.889 diagonals away, the root
// 0.083). A tip no end branch holds now gets a new end branch: the lowest and the highest
// vertex each have a leaf within 0.12 (the ends are broad). Measured 0.059 at the top; at the
// bottom, the femoral head (a ball about 0.1 across), 0.067 until session 10 and 0.101
// since: the head's tip stands at the centre of its top (FitOptions::tip_plateau), which the
// leaf inside the head covers, so it is no longer pulled down to the ball's surface.
TEST(Skeleton, FemurHasALeafAtEachEnd) {
  const Mesh m = load("femur.off");
  const Skeleton& s = rig_of("femur.off").skeleton;
  expect_tree(s);
  Eigen::Index top = 0, bottom = 0;
  m.V.col(2).maxCoeff(&top);
  m.V.col(2).minCoeff(&bottom);
  for (Eigen::Index v : {top, bottom}) {
    double best = 1e300;
    for (int l : leaves(s))
      best = std::min(best, (s.joints[l].position - m.V.row(v).transpose()).norm());
    EXPECT_LT(best, 0.12 * diagonal(m.V)) << "vertex " << v;
  }
}

// FitOptions::junction_merge_radii (stable mode): man and homer have two junctions at either
// resolution, the hips (3-way) and one for the neck and both arms (4-way) (surgery gives one 4-way
// joint on one and two 3-way joints 0.08 diagonals apart on the other; they now agree within
// 0.015). The qem mode keeps its joint tree's junctions.
TEST(Skeleton, StableExtractionHasOneShoulderJunction) {
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, "stable");
  for (const char* name : {"man.off", "homer.off"}) {
    SCOPED_TRACE(name);
    const Mesh m = load(name);
    const int up = std::string(name) == "man.off" ? 2 : 1;
    std::vector<Eigen::Vector3d> found;
    for (int sub = 0; sub < 2; ++sub) {
      const Skeleton s = rig_mesh(sub ? quality::subdivided(m, 1) : m, o).skeleton;
      const std::vector<int> degree = bone_degrees(s);
      std::vector<int> junctions;
      for (size_t j = 0; j < s.joints.size(); ++j)
        if (degree[j] >= 3) junctions.push_back(int(j));
      ASSERT_EQ(junctions.size(), 2u) << (sub ? "Loop x1" : "as read");
      if (s.joints[junctions[0]].position[up] > s.joints[junctions[1]].position[up])
        std::swap(junctions[0], junctions[1]);
      EXPECT_EQ(degree[junctions[0]], 3);
      EXPECT_EQ(degree[junctions[1]], 4);
      found.push_back(s.joints[junctions[1]].position);
    }
    EXPECT_LT((found[0] - found[1]).norm(), 0.03 * diagonal(m.V));
  }
}

TEST(Skeleton, GenusOneKnotGivesATree) {
  RigOptions o;
  o.compute_weights = false;
  RigResult r = rig_mesh(load("knot1.off"), o);
  expect_tree(r.skeleton);
  EXPECT_GE(r.skeleton.joints.size(), 3u);
}

// The cut loop still runs all the way round the knot, as read and after one Loop
// subdivision: every vertex within 0.15 diagonals of a bone (measured 0.103 and 0.091; the
// tube's mean distance is 0.056). Before session 8, a geodesic tip in the middle of a branch
// pulled its leaf there, leaving 0.236 of the tube without bones, and after subdivision one
// band chain took the shorter surface path through the loop's other half (0.253).
TEST(Skeleton, GenusOneKnotTreeRunsAllRoundTheLoop) {
  const Mesh m = load("knot1.off");
  RigOptions o;
  o.compute_weights = false;
  for (int levels : {0, 1}) {
    SCOPED_TRACE(levels ? "Loop x1" : "as read");
    const Skeleton s = rig_mesh(levels ? quality::subdivided(m, levels) : m, o).skeleton;
    expect_tree(s);
    double worst = 0;
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
      const Eigen::Vector3d p = m.V.row(v).transpose();
      double nearest = std::numeric_limits<double>::infinity();
      for (const Joint& j : s.joints)
        if (j.parent >= 0)
          nearest = std::min(nearest, segment_distance(p, s.joints[j.parent].position, j.position));
      worst = std::max(worst, nearest);
    }
    EXPECT_LT(worst, 0.15 * diagonal(m.V));
  }
}

// A ring curve skeleton (radius 0.4, 90 nodes) whose tube is thickest at three lobes
// (radius 0.05 + 0.01 cos 3θ), centred off the origin so that the lobe at 240° is nearest
// it; one node at a thin place (60°) has three times the region area of the others, as
// surgery's sampling can give. The node of largest region volume is that node; on a loop
// the root is the thickest place instead, and of the three near-equal lobes the one nearest
// the origin (the pipeline's bounding-box centre).
TEST(JointTree, LoopRootAtItsThickestPlace) {
  const int n = 90;
  const double pi = std::acos(-1.0);
  const Eigen::Vector3d centre(0.12, 0.04, 0.0);
  std::vector<Eigen::Vector3d> p;
  std::vector<double> r, area;
  std::vector<std::pair<int, int>> e;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * pi * i / n;
    p.push_back(centre + 0.4 * Eigen::Vector3d(std::cos(a), std::sin(a), 0));
    r.push_back(0.05 + 0.01 * std::cos(3 * a));
    area.push_back((i == 15 ? 3.0 : 1.0) * 2 * pi * r.back() * (2 * pi * 0.4 / n));
    e.push_back({i, (i + 1) % n});
  }
  const SyntheticCurve synthetic = synthetic_curve(p, r, area, e);
  const CurveSkeleton& curve = synthetic.curve;
  const NodeStats& stats = synthetic.stats;
  auto root_of = [&](const JointTreeOptions& o) {
    return Eigen::Vector3d(build_joint_tree(curve, stats, o).joints[0].position);
  };
  const Eigen::Vector3d lobe = curve.nodes.row(60).transpose();  // 240°
  JointTreeOptions opt;
  EXPECT_LT((root_of(opt) - lobe).norm(), 0.03);
  opt.root_smoothing = 0;  // the node of largest region volume
  EXPECT_LT((root_of(opt) - Eigen::Vector3d(curve.nodes.row(15).transpose())).norm(), 1e-9);
  opt.root_smoothing = 0.1;
  opt.loop_fraction = 1.01;  // never a loop: the same
  EXPECT_LT((root_of(opt) - Eigen::Vector3d(curve.nodes.row(15).transpose())).norm(), 1e-9);
}

// A body (9 nodes along x, radius 0.08), a leg hanging from its end node (6 nodes down y,
// the same radius) and a thin tail (radius 0.015) from the body's second node whose last
// node is joined to the leg's third node. The shortest-path tree from the root (the body's
// middle) leaves that join out: a cycle of 6.2 radii of the leg, the tail's nodes 0.19 of
// the others' radius. The tail stays one chain, cut at the leg: a leaf at its last node,
// reported as a fused end, with the cycle's other side walled off (the body's end node and
// the leg's first four nodes, not the near junction). With the rule off, the cycle (under
// cycle_radii) is a loop inside a limb: the chain at its cut, the whole tail, is dropped.
TEST(JointTree, FusedAppendageStaysOneChain) {
  std::vector<Eigen::Vector3d> p;
  std::vector<double> r;
  for (int i = 0; i < 9; ++i) p.push_back({0.05 * i, 0, 0}), r.push_back(0.08);    // 0..8 body
  for (int i = 1; i <= 6; ++i) p.push_back({0, -0.05 * i, 0}), r.push_back(0.08);  // 9..14 leg
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(-0.03, -0.02, 0.06), Eigen::Vector3d(-0.07, -0.06, 0.06),
        Eigen::Vector3d(-0.04, -0.13, 0.03)})
    p.push_back(q), r.push_back(0.015);  // 15..17 tail
  std::vector<double> area = r;
  area[4] *= 10;  // the root: the body's middle
  std::vector<std::pair<int, int>> e;
  for (int i = 0; i < 8; ++i) e.push_back({i, i + 1});  // the body
  e.push_back({0, 9});
  for (int i = 9; i < 14; ++i) e.push_back({i, i + 1});                // the leg
  e.push_back({1, 15}), e.push_back({15, 16}), e.push_back({16, 17});  // the tail
  e.push_back({17, 11});                                               // grown into the leg
  const SyntheticCurve synthetic = synthetic_curve(p, r, area, e);
  const CurveSkeleton& curve = synthetic.curve;
  const NodeStats& stats = synthetic.stats;
  const Eigen::Vector3d tip = p[17];
  auto leaf_at_tip = [&](const Skeleton& s) {
    for (int l : leaves(s))
      if ((s.joints[l].position - tip).norm() < 1e-9) return l;
    return -1;
  };
  JointTreeOptions opt;
  std::vector<FusedEnd> fused;
  const Skeleton s = build_joint_tree(curve, stats, opt, nullptr, &fused);
  expect_tree(s);
  const int leaf = leaf_at_tip(s);
  ASSERT_GE(leaf, 0);
  ASSERT_EQ(fused.size(), 1u);
  EXPECT_EQ(fused[0].joint, leaf);
  EXPECT_EQ(fused[0].walled_nodes, (std::vector<int>{0, 9, 10, 11, 12}));
  opt.fusion_radii = 0;
  const Skeleton off = build_joint_tree(curve, stats, opt, nullptr, &fused);
  EXPECT_EQ(leaf_at_tip(off), -1);
  EXPECT_TRUE(fused.empty());
}

// A fist: a palm node (radius 0.2, the root), a wrist chain and a thumb twig 0.19 long, and a
// knuckle twig only 0.09 long (0.45 of the palm's radius), as contraction may leave it. Its
// mesh region reaches 0.18 from the palm node, within the palm's own region (so it is no
// protrusion) and under 1.8 palm radii, but at least prune_keep_length (0.15): a limb, kept.
// Under a 1e-4 jitter the fist's knuckle twig was 0.095 long and was pruned (3 -> 2 leaves,
// the root 0.13 off). With its region reaching 0.12 it is pruned.
TEST(JointTree, ShortTwigWhoseRegionReachesFarIsALimb) {
  const std::vector<Eigen::Vector3d> p = {
      {-0.3, 0, 0}, {-0.15, 0, 0}, {0, 0, 0},      // wrist, palm
      {0, -0.1, 0}, {0, -0.19, 0}, {0.09, 0, 0}};  // thumb, knuckles
  const std::vector<double> r = {0.05, 0.1, 0.2, 0.05, 0.03, 0.05};
  std::vector<double> area = r;
  area[2] *= 10;  // the root: the palm
  const std::vector<std::pair<int, int>> e = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {2, 5}};
  auto knuckle_leaf = [&](double region_reach) {
    SyntheticCurve c = synthetic_curve(p, r, area, e);
    for (int i = 0; i < 6; ++i) c.stats.points[i] = {p[i]};
    for (int a = 0; a < 3; ++a)
      for (double sgn : {-0.2, 0.2}) {
        Eigen::Vector3d q = Eigen::Vector3d::Zero();
        q[a] = sgn;
        c.stats.points[2].push_back(q);  // the palm's region: 0.2 every way
      }
    c.stats.points[5].push_back({region_reach, 0, 0});
    c.stats.points[5].push_back({0.8 * region_reach, 0.05, 0});
    const Skeleton s = build_joint_tree(c.curve, c.stats, JointTreeOptions{});
    expect_tree(s);
    for (int l : leaves(s))
      if ((s.joints[l].position - p[5]).norm() < 1e-9) return true;
    return false;
  };
  EXPECT_TRUE(knuckle_leaf(0.18));
  EXPECT_FALSE(knuckle_leaf(0.12));
}

// A root (radius 0.1) with two limbs, a hip branch point 0.07 behind it (within the 0.8
// radii of merge_radii) and a rump branch point 0.06 behind the hip (within 0.8 of the
// hip's 0.08, but 0.13 from the root), each with its own limbs. Branch points merge from
// the one farthest from the root, so the joint tree is the same whichever of hip and rump
// has the lower node index (the rump merges into the hip, which is then too far from the
// root); in index order, the hip merged into the root first when it came first, and the
// rump was then out of reach.
TEST(JointTree, BranchPointMergesDoNotDependOnNodeOrder) {
  auto build = [](bool rump_first) {
    std::vector<Eigen::Vector3d> p = {{0, 0, 0}};  // 0: the root
    std::vector<double> r = {0.1};
    std::vector<std::pair<int, int>> e;
    auto chain = [&](int from, Eigen::Vector3d step, double radius) {
      for (int k = 1; k <= 3; ++k) {
        p.push_back(p[from] + k * step), r.push_back(radius);
        e.push_back({k == 1 ? from : int(p.size()) - 2, int(p.size()) - 1});
      }
    };
    chain(0, {0.1, 0, 0}, 0.05);
    chain(0, {0, 0.1, 0}, 0.05);
    const Eigen::Vector3d hip(-0.07, 0, 0), rump(-0.13, 0, 0);
    p.push_back(rump_first ? rump : hip), r.push_back(0.08);
    p.push_back(rump_first ? hip : rump), r.push_back(0.08);
    const int h = rump_first ? 8 : 7, q = rump_first ? 7 : 8;
    e.push_back({0, h});
    e.push_back({h, q});
    chain(h, {0, -0.1, 0}, 0.04);  // the hip's leg
    chain(q, {-0.1, 0, 0}, 0.03);  // the tail
    chain(q, {0, 0, -0.1}, 0.04);  // the other leg
    std::vector<double> area = r;
    area[0] *= 10;  // the root
    const SyntheticCurve synthetic = synthetic_curve(p, r, area, e);
    const CurveSkeleton& curve = synthetic.curve;
    const NodeStats& stats = synthetic.stats;
    JointTreeOptions opt;
    opt.fusion_radii = 0;
    const Skeleton s = build_joint_tree(curve, stats, opt);
    std::vector<std::pair<int, std::array<double, 3>>> joints;  // (bone degree, position)
    const std::vector<int> degree = bone_degrees(s);
    for (size_t j = 0; j < s.joints.size(); ++j) {
      const Eigen::Vector3d x = s.joints[j].position;
      joints.push_back({degree[j], {x.x(), x.y(), x.z()}});
    }
    std::sort(joints.begin(), joints.end());
    return joints;
  };
  const auto a = build(false), b = build(true);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[i].second[c], b[i].second[c], 1e-12);
  }
  int junctions = 0;  // the root and the merged hip-and-rump
  for (const auto& [d, x] : a) junctions += d >= 3;
  EXPECT_EQ(junctions, 2);
}

// Where the knot's loop is cut stays put after one Loop subdivision: the root within 0.03
// diagonals (measured 0.016) and the two leaves at the cut within 0.03 (0.018). The tube is
// nearly uniform, so its node of largest region volume (the root on a tree) was a matter of
// sampling: the root moved 0.22 and the leaves 0.185. JointTreeOptions::root_smoothing puts
// the root of a curve that is mostly loop at its thickest place instead, the knot's three
// lobes (within 0.8% of each other) told apart by their distance to the bounding box's
// centre. The joints are asserted in GenusOneKnotChainsStartAtTheCut.
TEST(Skeleton, GenusOneKnotCutStaysPutUnderSubdivision) {
  const Mesh m = load("knot1.off");
  RigOptions o;
  o.compute_weights = false;
  const Skeleton a = rig_mesh(m, o).skeleton;
  const Skeleton b = rig_mesh(quality::subdivided(m, 1), o).skeleton;
  const double diag = diagonal(m.V);
  EXPECT_LT((a.joints[0].position - b.joints[0].position).norm(), 0.03 * diag);
  std::vector<int> la = leaves(a), lb = leaves(b);
  ASSERT_EQ(la.size(), 2u);
  ASSERT_EQ(lb.size(), 2u);
  EXPECT_LT(quality::hausdorff(quality::positions(a, &la), quality::positions(b, &lb)),
            0.03 * diag);
}

// FitOptions::chain_cut_radii (stable mode): each band chain of the knot starts at the
// cross-section through its leaf at the cut, the loop's other side walled off. From one
// vertex on the tube's side the bands wrapped round the cut: the chains' last joints
// bunched by the leaf or left a gap (bones up to 0.158 diagonals at a spacing of 0.06), and
// after one Loop subdivision the joints moved 0.067. Now the longest bone is 0.087 at both
// resolutions and the joints stay within 0.03 (0.021; 0.0296 with a fixed step from the
// leaf instead of an even spread, which drifted by up to half a spacing over half the loop).
TEST(Skeleton, GenusOneKnotChainsStartAtTheCut) {
  const Mesh m = load("knot1.off");
  const double diag = diagonal(m.V);
  auto longest_bone = [&](const Skeleton& s) {
    double longest = 0;
    for (const Joint& j : s.joints)
      if (j.parent >= 0)
        longest = std::max(longest, (j.position - s.joints[j.parent].position).norm());
    return longest / diag;
  };
  RigOptions o;
  o.compute_weights = false;
  const Skeleton a = rig_mesh(m, o).skeleton;
  const Skeleton b = rig_mesh(quality::subdivided(m, 1), o).skeleton;
  EXPECT_LT(longest_bone(a), 0.1);
  EXPECT_LT(longest_bone(b), 0.1);
  EXPECT_LT(quality::hausdorff(quality::positions(a), quality::positions(b)), 0.03 * diag);
  RigOptions off = o;
  off.fit.chain_cut_radii = 0;
  EXPECT_GT(longest_bone(rig_mesh(m, off).skeleton), 0.12);
  off.fit.chain_fast_marching = false;  // it needs fast marching
  o.fit.chain_fast_marching = false;
  EXPECT_NO_THROW(validate(off));
  EXPECT_THROW(validate(o), Error);
}

TEST(Skeleton, DeterministicBytes) {
  Mesh m = load("homer.off");
  RigOptions o;
  o.compute_weights = false;
  std::string a = write_skeleton_json(m, rig_mesh(m, o).skeleton, nullptr);
  std::string b = write_skeleton_json(m, rig_mesh(m, o).skeleton, nullptr);
  EXPECT_EQ(a, b);
}

// Issue 3's size rule: the mesh scaled by 0.001 and by 1000 gives the same joint count and
// the same joints within 0.01 diagonals, on every closed mesh in both modes. rig_mesh snaps the
// normalized coordinates to a 2^-30 grid; before that the filled mannequin-devil bust got 24
// joints at x1000 instead of 26 (0.060 apart), and camel in the qem mode 52 instead of 51.
void expect_size_independent(const char* name, const std::string& mode) {
  SCOPED_TRACE(std::string(name) + ", " + mode);
  const Mesh m = load_closed(name);
  RigOptions o;
  o.compute_weights = false;
  set_extraction(o, mode);
  const Skeleton ref = rig_mesh(m, o).skeleton;
  const double diag = diagonal(m.V);
  for (double scale : {0.001, 1000.0}) {
    SCOPED_TRACE(scale);
    Mesh s = m;
    s.V *= scale;
    s.input_V *= scale;
    Skeleton k = rig_mesh(s, o).skeleton;
    ASSERT_EQ(k.joints.size(), ref.joints.size());
    for (auto& j : k.joints) j.position /= scale;
    EXPECT_LT(quality::hausdorff(quality::positions(k), quality::positions(ref)), 0.01 * diag);
  }
}

TEST(Skeleton, SizeIndependent) {
  for (const char* name :
       {"bull.off", "cactus.off", "camel.off", "cow.off", "dino.off", "elephant.off", "femur.off",
        "hand.off", "homer.off", "knot1.off", "man.off", "mannequin-devil.off"})
    expect_size_independent(name, "stable");
}

TEST(Skeleton, QemExtractionSizeIndependent) {
  for (const char* name :
       {"bull.off", "cactus.off", "camel.off", "cow.off", "dino.off", "elephant.off", "femur.off",
        "hand.off", "homer.off", "knot1.off", "man.off", "mannequin-devil.off"})
    expect_size_independent(name, "qem");
}

// Moved 100 diagonals from the origin, a mesh gives the same skeleton, moved: the same joints
// and parents, within 1e-6 diagonals (this held before the 2^-30 snap too).
TEST(Skeleton, SameSkeletonWhenMoved) {
  for (const char* name : {"camel.off", "man.off", "mannequin-devil.off"}) {
    SCOPED_TRACE(name);
    const Mesh m = load_closed(name);
    RigOptions o;
    o.compute_weights = false;
    const Skeleton ref = rig_mesh(m, o).skeleton;
    const double diag = diagonal(m.V);
    const Eigen::RowVector3d offset = Eigen::RowVector3d(100, -50, 25) * diag;
    Mesh s = m;
    s.V.rowwise() += offset;
    s.input_V.rowwise() += offset;
    const Skeleton k = rig_mesh(s, o).skeleton;
    ASSERT_EQ(k.joints.size(), ref.joints.size());
    for (size_t j = 0; j < k.joints.size(); ++j) {
      EXPECT_EQ(k.joints[j].parent, ref.joints[j].parent);
      EXPECT_LT((k.joints[j].position - offset.transpose() - ref.joints[j].position).norm(),
                1e-6 * diag);
    }
  }
}

// detail sets the band chains' spacing in the default extraction (0.12, 0.06 and 0.03
// diagonals): measured on man 27, 42 and 69 joints; the leaves stay at the named
// extremities at every detail, and the joints inside.
TEST(Skeleton, DetailAndMaxJointsTradeJointCount) {
  Mesh m = load("man.off");
  const WindingNumber wn(m.V, m.F);
  RigOptions o;
  o.compute_weights = false;
  std::vector<size_t> count;
  for (double detail : {0.0, 0.5, 1.0}) {
    o.detail = detail;
    const Skeleton s = rig_mesh(m, o).skeleton;
    SCOPED_TRACE("detail " + std::to_string(detail));
    expect_tree(s);
    quality::expect_extremities("man.off", m, s);
    EXPECT_EQ(quality::check_inside(wn, s).outside_joints, 0);
    count.push_back(s.joints.size());
  }
  EXPECT_LE(4 * count[0], 3 * count[1]);  // at least a quarter fewer at detail 0
  EXPECT_GE(3 * count[2], 4 * count[1]);  // at least a third more at detail 1
  o.detail = 0.5;
  o.max_joints = 10;
  Skeleton capped = rig_mesh(m, o).skeleton;
  expect_tree(capped);
  EXPECT_LE(capped.joints.size(), 10u);
}

// The modes' current names; "default", qem's name until session 7, is read as "qem".
TEST(Skeleton, ExtractionNames) {
  EXPECT_EQ(extraction_name("stable"), "stable");
  EXPECT_EQ(extraction_name("qem"), "qem");
  EXPECT_EQ(extraction_name("default"), "qem");
  EXPECT_THROW(extraction_name("fast"), Error);
}

TEST(Skeleton, RejectsBadOptions) {
  RigOptions o;
  o.detail = 1.5;
  EXPECT_THROW(validate(o), Error);
  o = {};
  o.max_joints = -1;
  EXPECT_THROW(validate(o), Error);
  try {
    o = {};
    o.detail = -0.1;
    validate(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_options);
  }
}

// ---- skeleton JSON ----

TEST(SkeletonJson, RoundTripsAndValidates) {
  Mesh m = load("hand.off");
  const Skeleton& s = rig_of("hand.off").skeleton;
  std::string json = write_skeleton_json(m, s, nullptr);
  EXPECT_NE(json.find("\"version\": 1"), std::string::npos);
  EXPECT_NE(json.find("\"vertices\": 1197, \"faces\": 2390"), std::string::npos);
  Skeleton back = read_skeleton_json(json);
  ASSERT_EQ(back.joints.size(), s.joints.size());
  for (size_t j = 0; j < s.joints.size(); ++j) {
    EXPECT_EQ(back.joints[j].name, s.joints[j].name);
    EXPECT_EQ(back.joints[j].parent, s.joints[j].parent);
    EXPECT_LT((back.joints[j].position - s.joints[j].position).norm(), 1e-6);
  }
  EXPECT_EQ(write_skeleton_json(m, back, nullptr), json);
}

TEST(SkeletonJson, WritesWeightsRows) {
  Mesh m = load("hand.off");
  Skeleton s;
  s.joints = {{"root", -1, {0, 0, 0}}, {"a", 0, {1, 0, 0}}};
  SkinWeights w;
  w.influences = 2;
  w.joints = Eigen::MatrixXi::Zero(m.input_V.rows(), 2);
  w.values = Eigen::MatrixXd::Zero(m.input_V.rows(), 2);
  w.joints.col(1).setOnes();
  w.values.col(0).setConstant(0.25);
  w.values.col(1).setConstant(0.75);
  auto doc = nlohmann::json::parse(write_skeleton_json(m, s, &w));
  EXPECT_EQ(doc["weights"]["influences"], 2);
  EXPECT_EQ(doc["weights"]["joints"].size(), size_t(m.input_V.rows()));
  EXPECT_EQ(doc["weights"]["values"][5][1], 0.75);
  EXPECT_TRUE(doc["joints"][0]["parent"].is_null());
}

TEST(SkeletonJson, ReorderParentsBeforeChildren) {
  std::string j = R"({"version":1,"joints":[{"name":"b","parent":1,"position":[1,2,3]},
                      {"name":"root","parent":null,"position":[0,0,0]}]})";
  Skeleton s = read_skeleton_json(j);
  ASSERT_EQ(s.joints.size(), 2u);
  EXPECT_EQ(s.joints[0].name, "root");
  EXPECT_EQ(s.joints[1].parent, 0);
  EXPECT_EQ(s.joints[1].position, Eigen::Vector3d(1, 2, 3));
}

TEST(SkeletonJson, RejectsInvalidSkeletons) {
  const char* bad[] = {
      "not json",
      R"({"joints":[]})",
      R"({"joints":[{"name":"a","parent":null,"position":[0,0,0]},{"name":"b","parent":null,"position":[0,0,0]}]})",
      R"({"joints":[{"name":"a","parent":null,"position":[0,0,0]},{"name":"a","parent":0,"position":[0,0,0]}]})",
      R"({"joints":[{"name":"a","parent":null,"position":[0,0]}]})",
      R"({"joints":[{"name":"a","parent":null,"position":[0,0,1e999]}]})",
      R"({"joints":[{"name":"r","parent":null,"position":[0,0,0]},{"name":"a","parent":2,"position":[0,0,0]},{"name":"b","parent":1,"position":[0,0,0]}]})",
      R"({"joints":[{"name":"a","parent":5,"position":[0,0,0]}]})",
      R"({"version":2,"joints":[{"name":"a","parent":null,"position":[0,0,0]}]})",
  };
  for (const char* j : bad) {
    try {
      read_skeleton_json(j);
      ADD_FAILURE() << "accepted: " << j;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::invalid_skeleton) << j;
    }
  }
}

// ---- the rig command ----

TEST(RigCommand, WritesSkeletonJsonAndSummary) {
  test::TempDir dir;
  auto r = test::run(test::sh_quote(test::meshrig_bin().string()) + " rig " +
                     test::sh_quote(test::mesh_path("elephant.off").string()) + " -o " +
                     test::sh_quote(dir.path().string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto summary = nlohmann::json::parse(r.out);
  EXPECT_GE(summary["joints"].get<int>(), 8);
  EXPECT_TRUE(summary["stage_seconds"].contains("contraction"));
  EXPECT_NE(r.err.find("contraction"), std::string::npos);  // the progress bar
  Skeleton s = read_skeleton_json(test::read_file(dir.path() / "elephant.skeleton.json"));
  EXPECT_EQ(s.joints.size(), size_t(summary["joints"].get<int>()));
  auto quiet = test::run(test::sh_quote(test::meshrig_bin().string()) + " rig " +
                         test::sh_quote(test::mesh_path("hand.off").string()) + " -o " +
                         test::sh_quote(dir.path().string()) + " --quiet --max-joints 12");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
  EXPECT_LE(read_skeleton_json(test::read_file(dir.path() / "hand.skeleton.json")).joints.size(),
            12u);
}

TEST(RigCommand, UnriggableMeshesFailWithTypedErrors) {
  test::TempDir dir, mesh_dir;
  const std::pair<const char*, const char*> cases[] = {
      {"hard/mesh_with_border.off", "open_mesh"},
      {"hard/elephant-with-holes.off", "open_mesh"},
      {"hard/blobby_3cc.off", "open_mesh"},
      {"mannequin-devil.off", "open_mesh"},      // has one 64-edge hole
      {"two-hands.off", "multiple_components"},  // written below: two closed copies
  };
  {
    // Two disjoint closed hands in one OFF file.
    Mesh h = load("hand.off");
    std::string off =
        "OFF\n" + std::to_string(2 * h.V.rows()) + " " + std::to_string(2 * h.F.rows()) + " 0\n";
    for (int c = 0; c < 2; ++c)
      for (int i = 0; i < h.V.rows(); ++i)
        off += std::to_string(h.V(i, 0) + 2.0 * c) + " " + std::to_string(h.V(i, 1)) + " " +
               std::to_string(h.V(i, 2)) + "\n";
    for (int c = 0; c < 2; ++c)
      for (int f = 0; f < h.F.rows(); ++f)
        off += "3 " + std::to_string(h.F(f, 0) + c * h.V.rows()) + " " +
               std::to_string(h.F(f, 1) + c * h.V.rows()) + " " +
               std::to_string(h.F(f, 2) + c * h.V.rows()) + "\n";
    test::write_file(mesh_dir.path() / "two-hands.off", off);
  }
  for (auto [file, code] : cases) {
    auto r = test::run(test::sh_quote(test::meshrig_bin().string()) + " rig " +
                       test::sh_quote(std::string(file) == "two-hands.off"
                                          ? (mesh_dir.path() / file).string()
                                          : test::mesh_path(file).string()) +
                       " -o " + test::sh_quote(dir.path().string()) + " --quiet");
    EXPECT_EQ(r.exit_code, 1) << file;
    EXPECT_NE(r.err.find(std::string("[") + code + "]"), std::string::npos)
        << file << ": " << r.err;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  auto bad = test::run(test::sh_quote(test::meshrig_bin().string()) + " rig " +
                       test::sh_quote(test::mesh_path("hand.off").string()) + " -o " +
                       test::sh_quote(dir.path().string()) + " --detail 2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("invalid_options"), std::string::npos);
}
