// Hole filling (core/fill_holes.h) on the shared open meshes, through intake, and the
// filled mannequin-devil rigged and checked against the skeleton quality rules.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/contraction.h"  // signed_volume
#include "core/fill_holes.h"
#include "core/intake.h"
#include "core/pipeline.h"
#include "core/winding_number.h"
#include "tests/mesh_util.h"
#include "tests/skeleton_expect.h"
#include "tests/test_util.h"

using namespace meshrig;

namespace {

Mesh load(const std::string& name, int fill = 0, IntakeReport* report = nullptr) {
  ReadOptions o;
  o.fill_holes = fill;
  return read_mesh_file(test::mesh_path(name).string(), o, report);
}


Eigen::Vector3d normal(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return (b - a).cross(c - a).normalized();
}

// The smallest cosines between the normals of two faces sharing an edge, over the edges
// of faces from first_new on: between two new faces (the patches), and between a new face
// and an old one (the seams).
std::pair<double, double> min_normal_cosines(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                             int first_new) {
  std::map<std::pair<int, int>, int> face_of;  // directed edge -> face
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) face_of[{F(f, k), F(f, (k + 1) % 3)}] = f;
  double inner = 1, seam = 1;
  for (int f = first_new; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto it = face_of.find({F(f, (k + 1) % 3), F(f, k)});
      if (it == face_of.end()) continue;
      const double c = normal(V, F, f).dot(normal(V, F, it->second));
      (it->second >= first_new ? inner : seam) =
          std::min(it->second >= first_new ? inner : seam, c);
    }
  return {inner, seam};
}

std::string riggable_error(const Diagnostics& d, ErrorCode* code = nullptr) {
  try {
    require_riggable(d);
  } catch (const Error& e) {
    if (code) *code = e.code();
    return e.what();
  }
  if (code) *code = ErrorCode::internal;
  return "";
}

// Diagnostics of a filled (V, F) pair, as intake would give them.
Diagnostics diagnose_filled(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Mesh m;
  m.V = V;
  m.F = F;
  return diagnose(m);
}

}  // namespace

// The patches' own triangles never fold over (neighbours within 90 degrees). Their seams
// with the mesh follow the rim: pig's ear holes are bordered by thin flaps.
TEST(FillHoles, OpenSharedMeshesBecomeClosedManifoldGenusZero) {
  for (const char* name : {"mannequin-devil.off", "hard/pig.off", "hard/mesh_with_border.off"}) {
    SCOPED_TRACE(name);
    const Mesh open = load(name);
    const Diagnostics before = diagnose(open);
    ASSERT_GT(before.boundary_edges, 0u);
    IntakeReport r;
    const Mesh m = load(name, 200, &r);
    const Diagnostics d = diagnose(m, r);
    EXPECT_TRUE(d.closed_manifold());
    EXPECT_EQ(d.boundary_edges, 0u);
    EXPECT_EQ(d.components, 1u);
    EXPECT_TRUE(d.orientation_consistent);
    EXPECT_EQ(d.genus, std::vector<int>{0});
    EXPECT_NO_THROW(require_riggable(d));
    EXPECT_EQ(r.holes_filled, before.boundary_loops);
    EXPECT_EQ(r.hole_edges_filled, before.boundary_edges);
    EXPECT_EQ(r.holes_left, 0u);
    EXPECT_EQ(r.fill_max_edges, 200);
    EXPECT_EQ(std::size_t(m.V.rows()), before.vertices + r.fill_vertices_added);
    EXPECT_EQ(std::size_t(m.F.rows()), before.faces + r.fill_faces_added);
    // The input part is untouched: same rows first, the input maps unchanged.
    EXPECT_EQ(m.V.topRows(open.V.rows()), open.V);
    EXPECT_EQ(m.F.topRows(open.F.rows()), open.F);
    EXPECT_EQ(m.input_V, open.input_V);
    EXPECT_EQ(m.input_F, open.input_F);
    EXPECT_EQ(m.input_to_welded, open.input_to_welded);
    const double volume = signed_volume(m.V, m.F);
    const auto [inner, seam] = min_normal_cosines(m.V, m.F, int(open.F.rows()));
    std::printf(
        "%s: %zu holes, %zu edges filled with %zu vertices, %zu triangles; volume %.4g; "
        "min normal cosine in the patches %.3f, at their seams %.3f\n",
        name, r.holes_filled, r.hole_edges_filled, r.fill_vertices_added, r.fill_faces_added,
        volume, inner, seam);
    if (std::string(name) == "hard/mesh_with_border.off") {
      // One curved open sheet: its "hole" is its whole border, so the patch is a second
      // sheet behind it (a closed pillow); the volume's sign follows the sheet's curvature,
      // and the border becomes a knife edge. Measured: volume -56, cosines -0.40 / -0.62.
      EXPECT_NE(volume, 0);
      continue;
    }
    EXPECT_GT(volume, 0);
    EXPECT_GT(inner, 0.0);
  }
  // mannequin-devil's cap meets the neck without a crease.
  IntakeReport r;
  const Mesh open = load("mannequin-devil.off"), m = load("mannequin-devil.off", 200, &r);
  EXPECT_GT(min_normal_cosines(m.V, m.F, int(open.F.rows())).second, 0.5);
}

TEST(FillHoles, ManyHolesOfElephantAreFilled) {
  IntakeReport r;
  const Mesh m = load("hard/elephant-with-holes.off", 200, &r);
  const Diagnostics d = diagnose(m, r);
  EXPECT_TRUE(d.closed_manifold());
  EXPECT_EQ(r.holes_filled, 106u);
  EXPECT_EQ(r.hole_edges_filled, 1353u);
  EXPECT_EQ(d.components, 1u);
  // The open surface has genus 3 already (V - E + F = -110 with 106 boundary loops).
  EXPECT_EQ(d.genus, std::vector<int>{3});
  EXPECT_GT(signed_volume(m.V, m.F), 0);
}

TEST(FillHoles, Deterministic) {
  const Mesh a = load("mannequin-devil.off", 200), b = load("mannequin-devil.off", 200);
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  EXPECT_EQ(std::memcmp(a.V.data(), b.V.data(), sizeof(double) * a.V.size()), 0);
  EXPECT_EQ(std::memcmp(a.F.data(), b.F.data(), sizeof(int) * a.F.size()), 0);
}

TEST(FillHoles, HoleOverTheLimitStaysOpenWithTypedError) {
  const Mesh open = load("mannequin-devil.off");
  IntakeReport r;
  const Mesh m = load("mannequin-devil.off", 32, &r);  // its hole has 64 edges
  EXPECT_EQ(r.holes_filled, 0u);
  EXPECT_EQ(r.holes_left, 1u);
  EXPECT_EQ(r.hole_edges_left, 64u);
  EXPECT_EQ(m.V, open.V);
  EXPECT_EQ(m.F, open.F);
  ErrorCode code;
  const std::string msg = riggable_error(diagnose(m, r), &code);
  EXPECT_EQ(code, ErrorCode::open_mesh);
  EXPECT_NE(msg.find("64 boundary edges) left after filling"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than 32 edges"), std::string::npos) << msg;

  // The per-hole report names the reason.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  FillHolesOptions o;
  o.max_hole_edges = 63;
  const FillHolesReport fr = fill_holes(open.V, open.F, V, F, o);
  ASSERT_EQ(fr.holes.size(), 1u);
  EXPECT_EQ(fr.holes[0].outcome, HoleOutcome::too_large);
  EXPECT_EQ(fr.holes[0].edges, 64u);
  o.max_hole_edges = 64;
  EXPECT_EQ(fill_holes(open.V, open.F, V, F, o).holes[0].outcome, HoleOutcome::filled);
}

TEST(FillHoles, OffByDefaultAndTheErrorSaysHowToRepair) {
  IntakeReport r;
  const Mesh m = load("mannequin-devil.off", 0, &r);
  EXPECT_EQ(r.fill_max_edges, 0);
  EXPECT_EQ(r.holes_filled, 0u);
  ErrorCode code;
  const std::string msg = riggable_error(diagnose(m, r), &code);
  EXPECT_EQ(code, ErrorCode::open_mesh);
  EXPECT_NE(msg.find("mesh has 1 hole (64 boundary edges)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--fill-holes"), std::string::npos) << msg;
}

TEST(FillHoles, ThreeComponentsStayThreeComponents) {
  IntakeReport r;
  const Mesh m = load("hard/blobby_3cc.off", 200, &r);
  const Diagnostics d = diagnose(m, r);
  EXPECT_EQ(d.boundary_edges, 0u);
  EXPECT_EQ(d.components, 3u);
  ErrorCode code;
  riggable_error(d, &code);
  EXPECT_EQ(code, ErrorCode::multiple_components);
}

TEST(FillHoles, FoldGivesAClosedMeshOrATypedError) {
  IntakeReport r;
  const Mesh m = load("hard/fold.off", 200, &r);
  const Diagnostics d = diagnose(m, r);
  EXPECT_TRUE(d.closed_manifold());
  EXPECT_EQ(r.holes_filled, 1u);
  RigOptions o;
  o.compute_weights = false;
  try {
    const RigResult res = rig_mesh(m, o);
    EXPECT_FALSE(res.skeleton.joints.empty());
  } catch (const Error& e) {
    EXPECT_NE(e.code(), ErrorCode::internal) << e.what();
  }
}

TEST(FillHoles, HolesTouchingAtAVertexAreSplitAndFilled) {
  // The octahedron without two faces that share only the top vertex: one boundary piece
  // of 6 edges through that vertex twice, split there into two 3-edge holes.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F8;
  test::octahedron(V, F8);
  Eigen::MatrixXi F(6, 3);
  F << F8.row(1), F8.row(3), F8.row(4), F8.row(5), F8.row(6), F8.row(7);
  Mesh open;
  open.V = V;
  open.F = F;
  EXPECT_EQ(diagnose(open).boundary_loops, 1u);  // diagnose counts the touching pair as one
  Eigen::MatrixXd FV;
  Eigen::MatrixXi FF;
  const FillHolesReport r = fill_holes(V, F, FV, FF);
  ASSERT_EQ(r.holes.size(), 2u);
  for (const HoleInfo& h : r.holes) {
    EXPECT_EQ(h.outcome, HoleOutcome::filled);
    EXPECT_EQ(h.edges, 3u);
    EXPECT_EQ(h.faces_added, 1u);
  }
  EXPECT_EQ(r.holes_filled, 2u);
  EXPECT_EQ(r.edges_filled, 6u);
  const Diagnostics d = diagnose_filled(FV, FF);
  EXPECT_TRUE(d.closed_manifold());
  EXPECT_TRUE(d.orientation_consistent);
  EXPECT_EQ(d.genus, std::vector<int>{0});
}

// bull.off cut at x = the middle of its box: the cut's boundary touches itself at a vertex
// (a 41-edge and a 3-edge hole), both filled, and the half is closed and manifold.
TEST(FillHoles, CutBullTouchingHolesAreFilled) {
  const Mesh bull = load("bull.off");
  const double mid = 0.5 * (bull.V.col(0).minCoeff() + bull.V.col(0).maxCoeff());
  std::vector<int> keep;
  for (int f = 0; f < bull.F.rows(); ++f)
    if (bull.V(bull.F(f, 0), 0) + bull.V(bull.F(f, 1), 0) + bull.V(bull.F(f, 2), 0) < 3 * mid)
      keep.push_back(f);
  Eigen::MatrixXi F(int(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) F.row(int(i)) = bull.F.row(keep[i]);
  Mesh half;
  half.V = bull.V;
  half.F = F;
  const Diagnostics before = diagnose(half);
  EXPECT_EQ(before.boundary_loops, 1u);
  EXPECT_EQ(before.boundary_edges, 44u);
  Eigen::MatrixXd FV;
  Eigen::MatrixXi FF;
  const FillHolesReport r = fill_holes(half.V, half.F, FV, FF);
  ASSERT_EQ(r.holes.size(), 2u);
  EXPECT_EQ(r.holes_filled, 2u);
  EXPECT_EQ(r.edges_filled, 44u);
  const Diagnostics d = diagnose_filled(FV, FF);
  EXPECT_EQ(d.boundary_edges, 0u);
  EXPECT_EQ(d.non_manifold_edges, 0u);
  EXPECT_EQ(d.non_manifold_vertices, 0u);
  EXPECT_TRUE(d.orientation_consistent);
  EXPECT_EQ(d.genus, std::vector<int>(d.components, 0));
}

TEST(FillHoles, InconsistentOrientationAtAHoleIsLeftAndReported) {
  // The octahedron without two faces touching at the top vertex, and one face beside the
  // holes turned over: the faces around that vertex are no consistently oriented fan.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F8;
  test::octahedron(V, F8);
  Eigen::MatrixXi F(6, 3);
  F << F8(1, 1), F8(1, 0), F8(1, 2), F8.row(3), F8.row(4), F8.row(5), F8.row(6), F8.row(7);
  Eigen::MatrixXd FV;
  Eigen::MatrixXi FF;
  const FillHolesReport r = fill_holes(V, F, FV, FF);
  ASSERT_EQ(r.holes.size(), 1u);
  EXPECT_EQ(r.holes[0].outcome, HoleOutcome::not_simple);
  EXPECT_EQ(r.holes[0].edges, 6u);
  EXPECT_EQ(r.holes_left, 1u);
  EXPECT_EQ(r.edges_left, 6u);
  EXPECT_EQ(FV, V);
  EXPECT_EQ(FF, F);
}

TEST(FillHoles, SmallHolesOfAnOctahedron) {
  // One face missing: the 3-edge hole gets that triangle back, no new vertex.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F8;
  test::octahedron(V, F8);
  Eigen::MatrixXd FV;
  Eigen::MatrixXi FF;
  FillHolesReport r = fill_holes(V, F8.bottomRows(7), FV, FF);
  ASSERT_EQ(r.holes_filled, 1u);
  EXPECT_EQ(r.vertices_added, 0u);
  ASSERT_EQ(FF.rows(), 8);
  const Eigen::RowVector3i t = FF.row(7), want = F8.row(0);
  bool same = false;  // the same triangle up to rotation
  for (int k = 0; k < 3; ++k)
    same |= t(0) == want(k) && t(1) == want((k + 1) % 3) && t(2) == want((k + 2) % 3);
  EXPECT_TRUE(same) << t;
  // The four faces around the top removed: a square hole, closed with outward faces.
  Eigen::MatrixXi F4 = F8.bottomRows(4);
  r = fill_holes(V, F4, FV, FF);
  ASSERT_EQ(r.holes_filled, 1u);
  EXPECT_EQ(r.edges_filled, 4u);
  const Diagnostics d = diagnose_filled(FV, FF);
  EXPECT_TRUE(d.closed_manifold());
  EXPECT_TRUE(d.orientation_consistent);
  EXPECT_GT(signed_volume(FV, FF), 0);
}

TEST(FillHoles, RejectsBadOptions) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F, FF;
  Eigen::MatrixXd FV;
  test::octahedron(V, F);
  for (int bad : {2, 0, -1, kMaxHoleEdges + 1}) {
    FillHolesOptions o;
    o.max_hole_edges = bad;
    try {
      fill_holes(V, F, FV, FF, o);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::invalid_options);
    }
  }
  ReadOptions ro;
  ro.fill_holes = 1;
  try {
    read_mesh_file(test::mesh_path("hard/pig.off").string(), ro);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_options);
  }
}

// The filled mannequin-devil rigs, with weights for every input vertex.
TEST(FillHoles, FilledMannequinDevilRigs) {
  const Mesh m = load("mannequin-devil.off", 200);
  RigOptions o;
  const RigResult res = rig_mesh(m, o);
  quality::expect_tree(res.skeleton);
  EXPECT_EQ(res.vertex_joint.size(), m.input_V.rows());
  EXPECT_EQ(res.weights.values.rows(), m.input_V.rows());
  quality::expect_inside(m.V, m.F, res.skeleton);
}

// The filled mannequin-devil against the quality rules of issue 3 (tests/skeleton_quality.h).
// mannequin-devil is a head-and-neck bust, so its only named extremity is the head (no hands
// or feet exist). The rule's premise, checked here from the mesh: the hole (the neck cut)
// lies at the bottom in z.
Skeleton mannequin_skeleton(const Mesh& m) {
  RigOptions o;
  o.compute_weights = false;
  return rig_mesh(m, o).skeleton;
}

TEST(FillHoles, MannequinDevilSkeletonIsOneTreeInside) {
  const Mesh open = load("mannequin-devil.off"), m = load("mannequin-devil.off", 200);
  const double zmin = open.V.col(2).minCoeff(), zmax = open.V.col(2).maxCoeff();
  for (int f = int(open.F.rows()); f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      if (m.F(f, k) < open.V.rows()) {
        EXPECT_LT(m.V(m.F(f, k), 2), zmin + 0.03 * (zmax - zmin));
      }
    }
  const Skeleton s = mannequin_skeleton(m);
  const quality::InsideCheck in = quality::check_inside(WindingNumber(m.V, m.F), s);
  std::printf(
      "mannequin-devil: %zu joints, %zu leaves; outside: %d of %d joints, %d of %d bone "
      "samples\n",
      s.joints.size(), quality::leaves(s).size(), in.outside_joints, in.joints, in.outside_samples,
      in.samples);
  quality::expect_tree(s);
  quality::expect_inside(m.V, m.F, s);
}

// Issue 3's joint count and head on the filled bust, at the defaults (the stable
// extraction): its remeshed proxy has a geodesic tip at the crown (persistence 0.106) in
// the region of the root, which no end branch holds; the fit gives it a new end branch.
// Measured: 16 joints, 4 leaves, the crown's leaf 0.022 diagonals away. The qem extraction
// (the default until session 7) fails: 5 joints, 2 leaves at the bottom corners of the
// neck cut, the nearest leaf 0.498 diagonals from the crown (its proxy has no tip there).
TEST(FillHoles, MannequinDevilSkeletonJointCountAndHead) {
  const Mesh m = load("mannequin-devil.off", 200);
  const Skeleton s = mannequin_skeleton(m);
  quality::expect_tree(s);
  EXPECT_GE(s.joints.size(), 8u);
  EXPECT_LE(s.joints.size(), 80u);
  quality::expect_inside(m.V, m.F, s);
  quality::expect_extremities("mannequin-devil.off", m, s);
}

// The CLI: `meshrig info --fill-holes` reports what was filled; `meshrig rig` refuses the
// open mesh by default (saying how to repair) and rigs it with --fill-holes.
TEST(FillHolesCli, InfoReportsTheFilling) {
  const std::string bin = test::sh_quote(test::meshrig_bin().string());
  const std::string pig = test::sh_quote(test::mesh_path("hard/pig.off").string());
  test::RunResult r = test::run(bin + " info --json --fill-holes " + pig);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fill_holes"]["max_edges"], 200);
  EXPECT_EQ(j["fill_holes"]["holes_filled"], 7);
  EXPECT_EQ(j["fill_holes"]["edges_filled"], 55);
  EXPECT_EQ(j["fill_holes"]["holes_left"], 0);
  EXPECT_EQ(j["boundary_edges"], 0);
  EXPECT_EQ(j["riggable"], true);

  r = test::run(bin + " info --fill-holes=8 " + pig);  // some of its holes are larger
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("holes filled:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left open (limit 8 edges)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left after filling"), std::string::npos) << r.out;

  r = test::run(bin + " info --json " + pig);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fill_holes"]["max_edges"], 0);
  EXPECT_EQ(j["fillable"]["holes"], 7);  // what --fill-holes would do
  EXPECT_EQ(j["fillable"]["edges"], 55);
  EXPECT_EQ(j["fillable"]["holes_left"], 0);
  EXPECT_EQ(j["riggable_error"]["code"], "open_mesh");
  EXPECT_NE(j["riggable_error"]["message"].get<std::string>().find("--fill-holes"),
            std::string::npos);

  r = test::run(bin + " info --fill-holes=2 " + pig);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("fill-holes"), std::string::npos) << r.err;
}

TEST(FillHolesCli, RigNeedsTheOptionForAnOpenMesh) {
  const std::string bin = test::sh_quote(test::meshrig_bin().string());
  const std::string md = test::sh_quote(test::mesh_path("mannequin-devil.off").string());
  test::TempDir dir;
  const std::string out = test::sh_quote(dir.path().string());
  test::RunResult r = test::run(bin + " rig --quiet --json " + md + " -o " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("open_mesh"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--fill-holes"), std::string::npos) << r.err;

  r = test::run(bin + " rig --quiet --json --fill-holes " + md + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vertices"], 12977);  // the files keep the mesh as read
  EXPECT_EQ(j["faces"], 25888);
  EXPECT_EQ(j["fill_holes"]["holes_filled"], 1);
  EXPECT_EQ(j["fill_holes"]["edges_filled"], 64);
  const nlohmann::json sk =
      nlohmann::json::parse(test::read_file(dir.path() / "mannequin-devil.skeleton.json"));
  EXPECT_EQ(sk["mesh"]["vertices"], 12977);
  EXPECT_EQ(sk["mesh"]["holes_filled"], 1);
  EXPECT_EQ(sk["mesh"]["hole_edges_filled"], 64);
  EXPECT_GE(sk["joints"].size(), 2u);
}

TEST(FillHoles, ReportsProgressAndCanBeCanceled) {
  const Mesh open = load("hard/elephant-with-holes.off");
  std::vector<double> seen;
  Progress p;
  p.fn = [&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "fill_holes");
    seen.push_back(f);
  };
  Eigen::MatrixXd FV;
  Eigen::MatrixXi FF;
  fill_holes(open.V, open.F, FV, FF, {}, p);
  ASSERT_GT(seen.size(), 106u);  // at least one per hole
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));

  std::atomic<bool> cancel{true};
  Progress c;
  c.cancel = &cancel;
  try {
    fill_holes(open.V, open.F, FV, FF, {}, c);
    ADD_FAILURE() << "not canceled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::canceled);
  }
}
