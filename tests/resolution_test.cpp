// The skeleton quality list of issue 3 at the benchmark's resolutions: man and homer after
// one and two Loop subdivisions (man 17.5k -> 70k -> 280k, homer 5k -> 20k -> 79k vertices)
// must give one tree of 8-80 joints lying inside the mesh, with a leaf at every named
// extremity (tests/skeleton_quality.h). 1.1M (man-3) is left to the benchmark (its column
// "extremities"): 8 s per run is too slow for the suite.
#include <gtest/gtest.h>

#include <string>

#include "core/intake.h"
#include "core/pipeline.h"
#include "core/subdivide.h"
#include "tests/skeleton_expect.h"
#include "tests/test_util.h"

using namespace meshrig;

namespace {

Mesh load(const std::string& name) {
  return read_mesh_file(test::mesh_path(name).string());
}

// Which of issue 3's checks a test asserts.
struct Checks {
  bool tree = false;         // one tree, 8-80 joints
  bool inside = false;       // every joint and >= 98% of the bone samples inside the mesh
  bool extremities = false;  // a leaf at every named extremity, at most 3 more leaves
};

// The named extremities are taken from the base mesh, not the subdivided one: they are the
// character's hands, feet and head, fixed by rules checked on renders of the shipped mesh,
// and subdivision resamples the same character (Loop's smoothing moves the base vertices by
// at most 0.02 diagonals on man and homer, asserted below, against the 0.05 tolerance). On
// the subdivided mesh the rules' vertex-level choices (the tip vertex, the sole's
// 0.01-diagonal band) would move with the sampling, and the test would measure them too.
// The inside check runs on the subdivided mesh: the one that was rigged.
void expect_quality_after_subdivision(const std::string& name, int levels, Checks checks) {
  const Mesh base = load(name);
  const Mesh sub = quality::subdivided(base, levels);
  const double diag = quality::diagonal(base.V);
  const double moved =
      (base.V - sub.V.topRows(base.V.rows())).rowwise().norm().maxCoeff();  // old vertices first
  EXPECT_LT(moved, 0.025 * diag);
  RigOptions o;
  o.compute_weights = false;
  const Skeleton s = rig_mesh(sub, o).skeleton;
  std::printf("%s after %d Loop subdivision(s): %lld vertices, %zu joints, %zu leaves\n",
              name.c_str(), levels, (long long)sub.V.rows(), s.joints.size(),
              quality::leaves(s).size());
  if (checks.tree) {
    quality::expect_tree(s);
    EXPECT_GE(s.joints.size(), 8u);
    EXPECT_LE(s.joints.size(), 80u);
  }
  if (checks.inside) quality::expect_inside(sub.V, sub.F, s);
  if (checks.extremities) quality::expect_extremities(name, base, s);
}

}  // namespace

TEST(Resolution, Man70kOneTreeInsideTheMesh) {
  expect_quality_after_subdivision("man.off", 1, {true, true, false});
}

// The head used to be pruned here: the shoulder junction lies at the neck (z 0.377 of the
// head's 0.486) and becomes the root, and the head branch above it was short next to the
// root's radius; it is kept as a protrusion now (JointTreeOptions::prune_protrude_radii).
// The skeleton of man still changes much with any change of the proxy (proxy 2000-6000
// vertices give different roots and 6-15 leaves; contraction stops at area ratio ~0.1).
TEST(Resolution, Man70kLeafAtEveryNamedExtremity) {
  expect_quality_after_subdivision("man.off", 1, {false, false, true});
}

TEST(Resolution, Man280kOneTreeWithLeavesAtTheNamedExtremities) {
  expect_quality_after_subdivision("man.off", 2, {true, false, true});
}

// This failed: the fit keeps joints 0.005 diagonals inside the 3000-vertex proxy, whose
// curled fingers deviate from the full surface by more, so one finger joint was 0.0004
// diagonals outside and 12 of 475 samples of the two finger bones next to it left the mesh.
// keep_inside_input now checks the skeleton against the input surface (4 of 532 outside).
TEST(Resolution, Man280kJointsInsideTheMesh) {
  expect_quality_after_subdivision("man.off", 2, {false, true, false});
}

TEST(Resolution, Homer20kOneTreeInsideTheMesh) {
  expect_quality_after_subdivision("homer.off", 1, {true, true, false});
}

// With the qem extraction (the default until session 7) this failed: the left foot's leaf
// was at the toes, 0.081 diagonals from the sole's centroid (the bound is 0.05). With the
// stable extraction: head 0.023, feet 0.028 and 0.043, hands 0.021 and 0.016.
TEST(Resolution, Homer20kLeafAtEveryNamedExtremity) {
  expect_quality_after_subdivision("homer.off", 1, {false, false, true});
}

TEST(Resolution, Homer79kAllChecks) {
  expect_quality_after_subdivision("homer.off", 2, {true, true, true});
}
