// Isotropic remeshing (core/remesh.h) on the shared meshes, normalized to a unit diagonal as
// the pipeline does: topology kept, target count met, well-shaped triangles, close to the
// input both ways, volume kept, a valid same-sheet map, the same result from a mesh and its
// Loop subdivision, byte-identical runs, cancellation. Also the closest-point tree it uses.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/closest_point.h"
#include "core/contraction.h"  // signed_volume
#include "core/error.h"
#include "core/intake.h"
#include "core/remesh.h"
#include "core/subdivide.h"
#include "tests/mesh_util.h"
#include "tests/test_util.h"

using namespace meshrig;

namespace {

struct Input {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
};

// A shared mesh after `levels` Loop subdivisions, centred, unit bounding-box diagonal.
Input load(const std::string& name, int levels = 0) {
  const Mesh m = read_mesh_file(test::mesh_path(name).string());
  Input in{m.V, m.F};
  if (levels > 0) loop_subdivide(m.V, m.F, SubdivideOptions{levels}, in.V, in.F);
  const Eigen::RowVector3d lo = in.V.colwise().minCoeff(), hi = in.V.colwise().maxCoeff();
  in.V = (in.V.rowwise() - 0.5 * (lo + hi)) / (hi - lo).norm();
  return in;
}

struct Result {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  Eigen::VectorXi map;
};

Result remesh(const Input& in, int target = 3000) {
  RemeshOptions o;
  o.target_vertices = target;
  Result r;
  remesh_isotropic(in.V, in.F, r.V, r.F, r.map, o);
  return r;
}

double area(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  double s = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    s += 0.5 * (b - a).cross(c - a).norm();
  }
  return s;
}

// The target edge length remesh_isotropic derives from the area.
double target_length(const Input& in, int target = 3000) {
  return std::sqrt(2 * area(in.V, in.F) / (std::sqrt(3.0) * target));
}

Diagnostics diagnose_remeshed(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Mesh m;
  m.V = V;
  m.F = F;
  return diagnose(m);
}

// Distances from the rows of P to the surface (V, F), sorted.
std::vector<double> distances(const Eigen::MatrixXd& P, const Eigen::MatrixXd& V,
                              const Eigen::MatrixXi& F) {
  const ClosestPointTree tree(V, F);
  std::vector<double> d(P.rows());
  for (int i = 0; i < P.rows(); ++i) {
    Eigen::Vector3d q;
    int f;
    d[i] = std::sqrt(tree.closest(P.row(i).transpose(), q, f));
  }
  std::sort(d.begin(), d.end());
  return d;
}

double percentile(const std::vector<double>& sorted, double p) {
  return sorted[size_t(p * double(sorted.size() - 1))];
}

std::vector<Eigen::Vector3d> vertex_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::vector<Eigen::Vector3d> N(V.rows(), Eigen::Vector3d::Zero());
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    for (int k = 0; k < 3; ++k) N[F(f, k)] += (b - a).cross(c - a);
  }
  return N;
}

struct Case {
  const char* name;
  int levels;
  double max_in_to_out;  // bound on the input -> output distance, in diagonals
  double p99_in_to_out;  // and on its 99th percentile
  double map_far;        // bound on every mapped vertex's distance, in L
  double map_near;       // least share of input vertices mapped within 1.5 L
  double map_agree;      // least share mapped to a vertex whose normal agrees
};

// Measured (defaults, target 3000), input -> output max / p99: elephant 0.016 / 0.008, its
// subdivision 0.014 / 0.007, hand 0.021 / 0.008, knot1 0.0018 / 0.0013, man 0.030 / 0.021:
// at L ~ 0.014 the man's fingers are about one edge thick and partly merge into a paddle
// (0.039 / 0.027 without RemeshOptions::max_error; see Remesh.AdaptiveKeepsFingers).
// The map's farthest vertex: 1.0-1.1 L, 0.64 L on knot1, 3.0 L at the man's fingers.
const Case kCases[] = {
    {"elephant.off", 0, 0.025, 0.013, 1.5, 1.0, 1.0},
    {"elephant.off", 1, 0.025, 0.013, 1.5, 1.0, 1.0},
    {"hand.off", 0, 0.03, 0.013, 1.5, 1.0, 1.0},
    {"knot1.off", 0, 0.004, 0.003, 1.0, 1.0, 1.0},
    {"man.off", 0, 0.06, 0.04, 4.0, 0.93, 0.99},
};

}  // namespace

TEST(ClosestPointTree, MatchesBruteForce) {
  const Input in = load("hand.off");
  const ClosestPointTree tree(in.V, in.F);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::vector<Eigen::Vector3d> N(in.F.rows());
  for (int f = 0; f < in.F.rows(); ++f) {
    const Eigen::Vector3d a = in.V.row(in.F(f, 0)), b = in.V.row(in.F(f, 1)),
                          c = in.V.row(in.F(f, 2));
    N[f] = (b - a).cross(c - a);
  }
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Vector3d n(u(rng), u(rng), u(rng));
    for (bool filtered : {false, true}) {
      double best = HUGE_VAL;
      for (int f = 0; f < in.F.rows(); ++f) {
        if (filtered && !(N[f].dot(n) > 0)) continue;
        const Eigen::Vector3d q = closest_point_on_triangle(
            p, in.V.row(in.F(f, 0)), in.V.row(in.F(f, 1)), in.V.row(in.F(f, 2)));
        best = std::min(best, (q - p).squaredNorm());
      }
      Eigen::Vector3d q;
      int face = -1;
      const double d = tree.closest(p, q, face, filtered ? &n : nullptr, i % in.F.rows());
      ASSERT_GE(face, 0);
      EXPECT_NEAR(d, best, 1e-15);
      EXPECT_NEAR((q - p).squaredNorm(), d, 1e-15);
      if (filtered) {
        EXPECT_GT(N[face].dot(n), 0);
      }
    }
  }
}

TEST(Remesh, QualityOnSharedMeshes) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.name) + " levels " + std::to_string(c.levels));
    const Input in = load(c.name, c.levels);
    const Result r = remesh(in);
    const double L = target_length(in);
    // Topology: closed, manifold, oriented, one piece, same genus.
    const Diagnostics before = diagnose_remeshed(in.V, in.F);
    const Diagnostics d = diagnose_remeshed(r.V, r.F);
    EXPECT_TRUE(d.closed_manifold());
    EXPECT_TRUE(d.orientation_consistent);
    EXPECT_EQ(d.components, 1u);
    EXPECT_EQ(d.genus, before.genus);
    EXPECT_GT(signed_volume(r.V, r.F), 0);  // still outward
    // Count: measured 2960 (elephant's subdivision) .. 3015 (man).
    EXPECT_NEAR(double(r.V.rows()), 3000.0, 300.0);
    // Edges: measured 99.8% or more within [0.6 L, 1.4 L], all within [0.44 L, 1.60 L] (the
    // shortest run across the man's fingers, which max_error keeps).
    int edges = 0, in_band = 0;
    double lmin = HUGE_VAL, lmax = 0;
    int below5 = 0, below10 = 0;
    for (int f = 0; f < r.F.rows(); ++f) {
      double amin = 180;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d a = r.V.row(r.F(f, k)), b = r.V.row(r.F(f, (k + 1) % 3)),
                              e = r.V.row(r.F(f, (k + 2) % 3));
        if (r.F(f, k) < r.F(f, (k + 1) % 3)) {
          const double l = (b - a).norm() / L;
          ++edges;
          in_band += l >= 0.6 && l <= 1.4;
          lmin = std::min(lmin, l);
          lmax = std::max(lmax, l);
        }
        const double cosv = (b - a).normalized().dot((e - a).normalized());
        amin = std::min(amin, std::acos(std::clamp(cosv, -1.0, 1.0)) * 180 / M_PI);
      }
      below5 += amin < 5;
      below10 += amin < 10;
    }
    EXPECT_GE(double(in_band), 0.97 * edges);
    EXPECT_GT(lmin, 0.12);
    EXPECT_LT(lmax, 2.0);
    // Angles: measured smallest 20.9 degrees (elephant).
    EXPECT_EQ(below5, 0);
    EXPECT_LE(below10, r.F.rows() / 1000);
    // Two-sided closeness. Output -> input: measured at most 0.0014 (the volume offset,
    // capped at 0.08 L); input -> output: see kCases.
    const std::vector<double> out_in = distances(r.V, in.V, in.F);
    const std::vector<double> in_out = distances(in.V, r.V, r.F);
    EXPECT_LT(out_in.back(), 0.002);
    EXPECT_LT(in_out.back(), c.max_in_to_out);
    EXPECT_LT(percentile(in_out, 0.99), c.p99_in_to_out);
    // Volume: measured within 0.6% (man), 0.35% on the others.
    const double vr = signed_volume(r.V, r.F) / signed_volume(in.V, in.F);
    EXPECT_NEAR(vr, 1.0, 0.01);
    // Map: every input vertex, a valid row near it, on its own sheet (normals agree).
    ASSERT_EQ(r.map.size(), in.V.rows());
    const std::vector<Eigen::Vector3d> nin = vertex_normals(in.V, in.F);
    const std::vector<Eigen::Vector3d> nout = vertex_normals(r.V, r.F);
    double far = 0;
    int near15 = 0, agree = 0;
    for (int i = 0; i < in.V.rows(); ++i) {
      ASSERT_GE(r.map[i], 0);
      ASSERT_LT(r.map[i], r.V.rows());
      const double dist = (in.V.row(i) - r.V.row(r.map[i])).norm() / L;
      far = std::max(far, dist);
      near15 += dist <= 1.5;
      agree += nin[i].dot(nout[r.map[i]]) > 0;
    }
    EXPECT_LT(far, c.map_far);
    EXPECT_GE(double(near15), c.map_near * in.V.rows());
    EXPECT_GE(double(agree), c.map_agree * in.V.rows());
    std::printf(
        "%s/%d: %d v, edges in band %.2f%%, [%.2f, %.2f] L, angles <10: %d, "
        "out->in %.5f, in->out %.5f (p99 %.5f), volume %.4f, map max %.2f L\n",
        c.name, c.levels, int(r.V.rows()), 100.0 * in_band / edges, lmin, lmax, below10,
        out_in.back(), in_out.back(), percentile(in_out, 0.99), vr, far);
  }
}

// The point of the stage: a mesh and its Loop subdivision (4x the vertices) give nearly
// the same proxy. Measured: vertices of one within 0.0088 (p99 0.0042) of the other's
// surface, the largest at the tail and trunk tip, where the chords of two different
// triangulations of a thin part differ; each within 0.0032 of the other's input (which
// are 0.0035 apart themselves).
TEST(Remesh, ShapeNotResolution) {
  const Input coarse = load("elephant.off"), fine = load("elephant.off", 1);
  ASSERT_GT(fine.V.rows(), 4 * coarse.V.rows() - 100);
  const Result a = remesh(coarse), b = remesh(fine);
  EXPECT_NEAR(double(a.V.rows()) / double(b.V.rows()), 1.0, 0.03);
  const std::vector<double> ab = distances(a.V, b.V, b.F), ba = distances(b.V, a.V, a.F);
  std::printf("elephant %d v vs its subdivision %d v: max %.5f / %.5f, p99 %.5f / %.5f\n",
              int(a.V.rows()), int(b.V.rows()), ab.back(), ba.back(), percentile(ab, 0.99),
              percentile(ba, 0.99));
  EXPECT_LT(ab.back(), 0.012);
  EXPECT_LT(ba.back(), 0.012);
  EXPECT_LT(percentile(ab, 0.99), 0.005);
  EXPECT_LT(percentile(ba, 0.99), 0.005);
  EXPECT_LT(distances(a.V, fine.V, fine.F).back(), 0.005);
  EXPECT_LT(distances(b.V, coarse.V, coarse.F).back(), 0.005);
}

// Curvature-adaptive sizing (an option, off by default): the man's fingers keep more of their
// shape. Measured with adaptive 0.4: input -> output 0.019 (0.030 without), 2820 vertices,
// smallest angle 7.0 degrees (one face below 10), edges from 0.13 L to 1.8 L.
TEST(Remesh, AdaptiveKeepsFingers) {
  const Input in = load("man.off");
  RemeshOptions o;
  o.adaptive = 0.4;
  Result r;
  remesh_isotropic(in.V, in.F, r.V, r.F, r.map, o);
  const Diagnostics d = diagnose_remeshed(r.V, r.F);
  EXPECT_TRUE(d.closed_manifold());
  EXPECT_TRUE(d.orientation_consistent);
  EXPECT_EQ(d.genus, std::vector<int>{0});
  EXPECT_NEAR(double(r.V.rows()), 3000.0, 300.0);
  const std::vector<double> in_out = distances(in.V, r.V, r.F);
  std::printf("man adaptive 0.4: %d v, in->out %.5f (p99 %.5f)\n", int(r.V.rows()), in_out.back(),
              percentile(in_out, 0.99));
  EXPECT_LT(in_out.back(), 0.026);
  EXPECT_LT(distances(r.V, in.V, in.F).back(), 0.002);
  EXPECT_NEAR(signed_volume(r.V, r.F) / signed_volume(in.V, in.F), 1.0, 0.01);
  int thin = 0;
  for (int f = 0; f < r.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = r.V.row(r.F(f, k)), b = r.V.row(r.F(f, (k + 1) % 3)),
                            c = r.V.row(r.F(f, (k + 2) % 3));
      thin += (b - a).normalized().dot((c - a).normalized()) > std::cos(5 * M_PI / 180);
    }
  EXPECT_LE(thin, 2);
}

// A much finer input (44x the target) still reaches the target: the collapse passes repeat
// within a round and the count feedback waits for them (it used to blow up to 61k vertices
// from man.off's 280k). Measured: 987 vertices, 99.8% of the edges within [0.6 L, 1.4 L].
TEST(Remesh, FineInputReachesTarget) {
  const Input in = load("elephant.off", 2);
  ASSERT_GT(in.V.rows(), 44000);
  const Result r = remesh(in, 1000);
  const Diagnostics d = diagnose_remeshed(r.V, r.F);
  EXPECT_TRUE(d.closed_manifold());
  EXPECT_EQ(d.genus, std::vector<int>{3});
  EXPECT_NEAR(double(r.V.rows()), 1000.0, 100.0);
  EXPECT_LT(distances(r.V, in.V, in.F).back(), 0.003);
}

TEST(Remesh, Deterministic) {
  const Input in = load("hand.off");
  const Result a = remesh(in, 2000), b = remesh(in, 2000);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.map, b.map);
}

// The same mesh normalized from another scale (x0.001, x1000) differs in the last bits of
// its coordinates; the remeshing must not branch on them. The two halves of a split edge
// are equal but for those bits, and the order of their splits used to decide the
// connectivity: cow was remeshed to 2988 vertices as read and to 2990 scaled by 0.001.
TEST(Remesh, SameConnectivityAtAnyScale) {
  for (const char* name : {"cow.off", "bull.off", "hand.off"}) {
    SCOPED_TRACE(name);
    const Mesh m = read_mesh_file(test::mesh_path(name).string());
    const Result ref = remesh(load(name));
    for (double scale : {0.001, 1000.0}) {
      SCOPED_TRACE(scale);
      Input in{m.V * scale, m.F};
      const Eigen::RowVector3d lo = in.V.colwise().minCoeff(), hi = in.V.colwise().maxCoeff();
      in.V = (in.V.rowwise() - 0.5 * (lo + hi)) / (hi - lo).norm();
      ASSERT_NE(in.V, load(name).V);  // the last bits differ
      const Result r = remesh(in);
      ASSERT_EQ(r.F, ref.F);
      EXPECT_LT((r.V - ref.V).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_EQ(r.map, ref.map);
    }
  }
}

TEST(Remesh, SmallTargetsKeepTopology) {
  for (const char* name : {"knot1.off", "hand.off"}) {
    SCOPED_TRACE(name);
    const Input in = load(name);
    const Result r = remesh(in, 300);
    const Diagnostics d = diagnose_remeshed(r.V, r.F);
    EXPECT_TRUE(d.closed_manifold());
    EXPECT_TRUE(d.orientation_consistent);
    EXPECT_EQ(d.genus, diagnose_remeshed(in.V, in.F).genus);
    EXPECT_NEAR(double(r.V.rows()), 300.0, 60.0);
  }
  // An octahedron to a tetrahedron's worth: it never goes below 4 vertices.
  Input oct;
  test::octahedron(oct.V, oct.F);
  const Result r = remesh(oct, 4);
  EXPECT_GE(r.V.rows(), 4);
  EXPECT_TRUE(diagnose_remeshed(r.V, r.F).closed_manifold());
}

// Faces flipped at random (intake reports inconsistent orientation but lets it through):
// the result is consistently oriented, outward.
TEST(Remesh, InconsistentOrientationIsFixed) {
  Input in = load("knot1.off");
  const double before = signed_volume(in.V, in.F);
  for (int f = 0; f < in.F.rows(); f += 3) std::swap(in.F(f, 1), in.F(f, 2));
  ASSERT_FALSE(diagnose_remeshed(in.V, in.F).orientation_consistent);
  const Result r = remesh(in, 1000);
  const Diagnostics d = diagnose_remeshed(r.V, r.F);
  EXPECT_TRUE(d.closed_manifold());
  EXPECT_TRUE(d.orientation_consistent);
  EXPECT_EQ(d.genus, std::vector<int>{1});
  EXPECT_NEAR(signed_volume(r.V, r.F) / before, 1.0, 0.02);
  Input cube;
  const Mesh m = read_mesh_file(test::mesh_path("hard/cube-shuffled.off").string());
  cube.V = m.V;
  cube.F = m.F;
  const Result c = remesh(cube, 500);
  EXPECT_TRUE(diagnose_remeshed(c.V, c.F).orientation_consistent);
  EXPECT_GT(signed_volume(c.V, c.F), 0);
}

TEST(Remesh, CancelThrows) {
  const Input in = load("hand.off");
  std::atomic<bool> cancel{false};
  Progress p;
  p.cancel = &cancel;
  int calls = 0;
  p.fn = [&](std::string_view stage, double fraction) {
    EXPECT_EQ(stage, "remesh");
    ++calls;
    if (fraction > 0.3) cancel = true;
  };
  Eigen::MatrixXd RV;
  Eigen::MatrixXi RF;
  Eigen::VectorXi map;
  try {
    remesh_isotropic(in.V, in.F, RV, RF, map, {}, p);
    ADD_FAILURE() << "not canceled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::canceled);
  }
  EXPECT_GE(calls, 3);
}

TEST(Remesh, RejectsBadInput) {
  Input oct;
  test::octahedron(oct.V, oct.F);
  Eigen::MatrixXd RV;
  Eigen::MatrixXi RF;
  Eigen::VectorXi map;
  auto code = [&](const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const RemeshOptions& o) {
    try {
      remesh_isotropic(V, F, RV, RF, map, o);
    } catch (const Error& e) {
      return e.code();
    }
    return ErrorCode::internal;
  };
  RemeshOptions bad;
  bad.target_vertices = 3;
  EXPECT_EQ(code(oct.V, oct.F, bad), ErrorCode::invalid_options);
  bad = {};
  bad.iterations = 0;
  EXPECT_EQ(code(oct.V, oct.F, bad), ErrorCode::invalid_options);
  bad = {};
  bad.min_scale = 0;
  EXPECT_EQ(code(oct.V, oct.F, bad), ErrorCode::invalid_options);
  bad = {};
  bad.adaptive = -1;
  EXPECT_EQ(code(oct.V, oct.F, bad), ErrorCode::invalid_options);
  const Eigen::MatrixXi open = oct.F.topRows(7);
  EXPECT_EQ(code(oct.V, open, {}), ErrorCode::open_mesh);
  // Two tetrahedra sharing the edge (0, 1): four faces at one edge.
  Eigen::MatrixXd TV(6, 3);
  TV << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1;
  Eigen::MatrixXi TF(8, 3);
  TF << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 1, 4, 0, 5, 1, 0, 4, 5, 1, 5, 4;
  EXPECT_EQ(code(TV, TF, {}), ErrorCode::non_manifold);
  Eigen::MatrixXi out_of_range = oct.F;
  out_of_range(3, 2) = 6;
  EXPECT_EQ(code(oct.V, out_of_range, {}), ErrorCode::malformed_file);
}
