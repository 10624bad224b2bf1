// Geodesic tips (core/geodesic_tips): the persistent maxima of the average geodesic
// distance are the ends of a shape's protrusions, the longest first.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/edge_graph.h"
#include "core/error.h"
#include "core/geodesic_tips.h"
#include "core/subdivide.h"
#include "tests/mesh_util.h"
#include "tests/skeleton_quality.h"

using namespace meshrig;

namespace {

// A unit sphere (octahedron, 4 Loop subdivisions, projected) with three bumps of heights
// 0.9, 0.5 and 0.25 towards +x, +y and +z.
void bumpy_sphere(Eigen::MatrixXd& V, Eigen::MatrixXi& F, const Eigen::Matrix3d& dirs,
                  const Eigen::Vector3d& heights) {
  Eigen::MatrixXd V0;
  Eigen::MatrixXi F0;
  test::octahedron(V0, F0);
  loop_subdivide(V0, F0, SubdivideOptions{4}, V, F);
  for (int v = 0; v < V.rows(); ++v) {
    Eigen::Vector3d p = V.row(v).transpose().normalized();
    double r = 1;
    for (int b = 0; b < 3; ++b) {
      const double a = std::acos(std::clamp(p.dot(dirs.col(b)), -1.0, 1.0));
      r += heights[b] * std::exp(-(a * a) / (0.25 * 0.25));
    }
    V.row(v) = (r * p).transpose();
  }
}

// A unit sphere (octahedron, `levels` Loop subdivisions) turned by `turn` radians about
// (1, 2, 3), so each turn samples it differently, with a flat-topped mesa 0.8 high whose top
// (0.5 radians across) faces +x.
void mesa_sphere(int levels, double turn, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  Eigen::MatrixXd V0;
  Eigen::MatrixXi F0;
  test::octahedron(V0, F0);
  loop_subdivide(V0, F0, SubdivideOptions{levels}, V, F);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(turn, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (int v = 0; v < V.rows(); ++v) {
    const Eigen::Vector3d p = (R * V.row(v).transpose()).normalized();
    const double a = std::acos(std::clamp(p.x(), -1.0, 1.0));
    V.row(v) = ((1 + 0.8 * std::clamp((0.7 - a) / 0.2, 0.0, 1.0)) * p).transpose();
  }
}

}  // namespace

TEST(GeodesicTips, BumpsOfASphereInOrderOfHeight) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  const Eigen::Matrix3d dirs = Eigen::Matrix3d::Identity();
  bumpy_sphere(V, F, dirs, Eigen::Vector3d(0.9, 0.6, 0.4));
  GeodesicTipsOptions o;
  o.min_persistence = 0.1;  // the spheres' own maxima stay below 0.06
  const std::vector<GeodesicTip> tips = geodesic_tips(V, F, o);
  ASSERT_EQ(tips.size(), 3u);
  EXPECT_EQ(tips[0].persistence, std::numeric_limits<double>::infinity());
  for (int b = 0; b < 3; ++b) {
    SCOPED_TRACE(b);
    EXPECT_GT(V.row(tips[b].vertex).normalized().dot(dirs.col(b).transpose()), 0.99);
  }
  // The persistence of a bump is about how far its top stands out (AGD rises along it).
  EXPECT_GT(tips[1].persistence, tips[2].persistence);
  EXPECT_GT(tips[2].persistence, 0.1);
  // A higher threshold keeps the higher bumps only; a plain sphere has one tip.
  o.min_persistence = tips[2].persistence * 1.01;
  EXPECT_EQ(geodesic_tips(V, F, o).size(), 2u);
  bumpy_sphere(V, F, dirs, Eigen::Vector3d::Zero());
  o.min_persistence = 0.1;
  EXPECT_EQ(geodesic_tips(V, F, o).size(), 1u);
}

TEST(EdgeGraph, ShortestPathsAndPredecessors) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  test::octahedron(V, F);
  std::vector<int> prev;
  const std::vector<double> d = shortest_paths(edge_graph(V, F), 0, &prev);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_EQ(prev[0], -1);
  int opposite = 0;
  for (int v = 1; v < V.rows(); ++v)
    if ((V.row(v) + V.row(0)).norm() < 1e-9) opposite = v;
  EXPECT_NEAR(d[opposite], 2 * std::sqrt(2.0), 1e-12);  // two edges of length sqrt(2)
  EXPECT_GE(prev[opposite], 0);
  EXPECT_EQ(prev[prev[opposite]], 0);
  // Blocked vertices are not entered: with all four around the equator but one blocked, the
  // path to the opposite vertex runs through that one; with all four blocked, there is none.
  std::vector<char> blocked(V.rows(), 0);
  int open = -1;
  for (int v = 1; v < V.rows(); ++v)
    if (v != opposite) {
      if (open < 0)
        open = v;
      else
        blocked[v] = 1;
    }
  const std::vector<double> around = shortest_paths(edge_graph(V, F), 0, &prev, &blocked);
  EXPECT_NEAR(around[opposite], 2 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(prev[opposite], open);
  blocked[open] = 1;
  const std::vector<double> none = shortest_paths(edge_graph(V, F), 0, &prev, &blocked);
  EXPECT_TRUE(std::isinf(none[opposite]));
  EXPECT_EQ(prev[opposite], -1);
}

// GeodesicTipsOptions::plateau: on a flat top the AGD maximum lands anywhere on it, as the
// sampling decides; the centre of the tip's top stays near the middle. Measured over 12
// samplings (two resolutions, six turns): the maximum 0.182 radians off the mesa's axis on
// average, the centre 0.089 (plateau 0.1); without plateau the centre is the maximum.
TEST(GeodesicTips, PlateauCentreStaysOnAFlatTop) {
  double off_max = 0, off_centre = 0;
  int samplings = 0;
  for (int levels : {3, 4})
    for (double turn : {0.0, 0.2, 0.4, 0.6, 0.8, 1.0}) {
      SCOPED_TRACE(testing::Message() << levels << " levels, turn " << turn);
      Eigen::MatrixXd V;
      Eigen::MatrixXi F;
      mesa_sphere(levels, turn, V, F);
      GeodesicTipsOptions o;
      o.min_persistence = 0.1;
      for (const GeodesicTip& t : geodesic_tips(V, F, o)) EXPECT_EQ(t.centre, t.vertex);
      o.plateau = 0.1;
      const std::vector<GeodesicTip> tips = geodesic_tips(V, F, o);
      auto off_axis = [&](int v) { return std::acos(std::min(1.0, V.row(v).normalized().x())); };
      const GeodesicTip* mesa = nullptr;  // the tip on the mesa
      for (const GeodesicTip& t : tips)
        if (!mesa || off_axis(t.vertex) < off_axis(mesa->vertex)) mesa = &t;
      ASSERT_NE(mesa, nullptr);
      ASSERT_LT(off_axis(mesa->vertex), 0.7);
      off_max += off_axis(mesa->vertex);
      off_centre += off_axis(mesa->centre);
      ++samplings;
    }
  off_max /= samplings;
  off_centre /= samplings;
  EXPECT_GT(off_max, 0.15);
  EXPECT_LT(off_centre, 0.6 * off_max);
}

// GeodesicTipsOptions::fast_marching, on cow (unit diagonal) as read and after one Loop
// subdivision. By edge paths its ears' tips persist 0.043-0.056 and its +z horn's
// 0.051-0.058, so no threshold keeps the horns and not the ears at both samplings (the
// fit's twig rule takes 0.045). Marched: horns 0.055-0.062, ears 0.038-0.041.
TEST(GeodesicTips, MarchedPersistenceTellsCowsHornsFromItsEars) {
  Eigen::MatrixXd V0, V;
  Eigen::MatrixXi F0, F;
  test::read_off_triangles("cow.off", V0, F0);
  V0 /= quality::diagonal(V0);
  const Eigen::RowVector3d centre = 0.5 * (V0.colwise().maxCoeff() + V0.colwise().minCoeff());
  // Where the ends are (the head is at +x, up at +y), from the centre.
  const Eigen::Vector3d horn(0.337, 0.251, 0.062), ear(0.264, 0.217, 0.110);
  // Over both samplings: the horns' lowest and the ears' highest persistence.
  double edge_horn = 1, edge_ear = 0, marched_horn = 1, marched_ear = 0;
  for (int levels : {0, 1}) {
    SCOPED_TRACE(levels);
    loop_subdivide(V0, F0, SubdivideOptions{levels}, V, F);
    // Per end (+z horn, -z horn, +z ear, -z ear): the persistence of the tip nearest it.
    auto persistence = [&](bool marched) {
      GeodesicTipsOptions o;
      o.min_persistence = 0.02;
      o.fast_marching = marched;
      const std::vector<GeodesicTip> tips = geodesic_tips(V, F, o);
      std::vector<double> p;
      for (Eigen::Vector3d end : {horn, ear})
        for (double side : {1.0, -1.0}) {
          const Eigen::Vector3d at(end.x(), end.y(), side * end.z());
          const GeodesicTip* best = nullptr;
          auto off = [&](const GeodesicTip& t) {
            return (Eigen::Vector3d((V.row(t.vertex) - centre).transpose()) - at).norm();
          };
          for (const GeodesicTip& t : tips)
            if (!best || off(t) < off(*best)) best = &t;
          EXPECT_LT(best ? off(*best) : 1.0, 0.01);
          p.push_back(best ? best->persistence : 0.0);
        }
      return p;
    };
    const std::vector<double> edges = persistence(false), marched = persistence(true);
    edge_horn = std::min({edge_horn, edges[0], edges[1]});
    edge_ear = std::max({edge_ear, edges[2], edges[3]});
    marched_horn = std::min({marched_horn, marched[0], marched[1]});
    marched_ear = std::max({marched_ear, marched[2], marched[3]});
  }
  EXPECT_GT(edge_ear, edge_horn);  // measured 0.056 and 0.051
  EXPECT_GE(marched_horn, 0.05);   // 0.055
  EXPECT_LE(marched_ear, 0.042);   // 0.041
}

// fast_marching needs the faces.
TEST(GeodesicTips, MarchingWithoutFacesIsRefused) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  test::octahedron(V, F);
  GeodesicTipsOptions o;
  o.fast_marching = true;
  EXPECT_THROW(geodesic_tips(V, edge_graph(V, F), o), Error);
  EXPECT_EQ(geodesic_tips(V, F, o).size(), geodesic_tips(V, edge_graph(V, F), o, &F).size());
}
