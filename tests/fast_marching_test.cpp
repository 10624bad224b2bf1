#include "core/fast_marching.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/edge_graph.h"
#include "tests/skeleton_quality.h"

using namespace meshrig;

namespace {

// The unit sphere: an octahedron Loop-subdivided `levels` times, projected onto the sphere.
Mesh sphere(int levels) {
  Mesh m;
  m.V.resize(6, 3);
  m.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  m.input_V = m.V;
  Mesh s = quality::subdivided(m, levels);
  for (Eigen::Index i = 0; i < s.V.rows(); ++i) s.V.row(i).normalize();
  return s;
}

}  // namespace

// From the north pole (vertex 4) the geodesic distance is the polar angle. Dijkstra's edge
// paths run long, and their error does not shrink as the sphere is sampled more finely;
// fast marching's does (measured, largest errors: 0.110, 0.058, 0.031 at 258, 1026, 4098
// vertices; Dijkstra's 0.257, 0.253, 0.252).
TEST(FastMarching, SphereDistanceIsThePolarAngle) {
  double previous = 1e9;
  for (int levels : {3, 4, 5}) {
    SCOPED_TRACE(levels);
    const Mesh s = sphere(levels);
    std::vector<int> prev;
    const std::vector<double> d = fast_marching(s.V, s.F, vertex_faces(s.F, s.V.rows()), 4, &prev);
    const std::vector<double> g = shortest_paths(edge_graph(s.V, s.F), 4);
    double march = 0, edges = 0;
    for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
      const double exact = std::acos(std::clamp(s.V(v, 2), -1.0, 1.0));
      march = std::max(march, std::abs(d[v] - exact));
      edges = std::max(edges, std::abs(g[v] - exact));
    }
    EXPECT_GT(edges, 0.2);
    EXPECT_LT(march, 0.5 * edges);
    EXPECT_LT(march, 0.6 * previous);  // about halves with each level
    if (levels == 5) {
      EXPECT_LT(march, 0.04);
    }
    previous = march;
    for (Eigen::Index v = 0; v < s.V.rows(); ++v) {  // previous leads to the source
      int at = int(v), steps = 0;
      while (prev[at] >= 0 && steps < s.V.rows()) at = prev[at], ++steps;
      EXPECT_EQ(at, 4);
    }
  }
}

// A blocked belt round the equator: the southern half is not reached.
TEST(FastMarching, BlockedVerticesStopTheFront) {
  const Mesh s = sphere(3);
  std::vector<char> blocked(s.V.rows(), 0);
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) blocked[v] = std::abs(s.V(v, 2)) < 0.2;
  const std::vector<double> d =
      fast_marching(s.V, s.F, vertex_faces(s.F, s.V.rows()), 4, nullptr, &blocked);
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    if (s.V(v, 2) > 0.2) {
      EXPECT_TRUE(std::isfinite(d[v]));
    } else {
      EXPECT_FALSE(std::isfinite(d[v]));
    }
  }
}

// Several sources, each at its own starting distance: the north pole at 0 and the south
// pole at 0.3 give the nearer of the polar angle and 0.3 plus the angle from the south pole
// (within the one-source error at this level, 0.058); one source at 0 is the one-source
// overload, bit for bit.
TEST(FastMarching, SeveralSourcesAtTheirStartingDistances) {
  const Mesh s = sphere(4);
  const std::vector<std::vector<int>> vf = vertex_faces(s.F, s.V.rows());
  std::vector<int> prev;
  const std::vector<double> d = fast_marching(s.V, s.F, vf, {{4, 0.0}, {5, 0.3}}, &prev);
  EXPECT_EQ(d[4], 0.0);
  EXPECT_EQ(d[5], 0.3);
  const double pi = std::acos(-1.0);
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    const double polar = std::acos(std::clamp(s.V(v, 2), -1.0, 1.0));
    EXPECT_NEAR(d[v], std::min(polar, 0.3 + pi - polar), 0.06) << v;
    int at = int(v), steps = 0;
    while (prev[at] >= 0 && steps < s.V.rows()) at = prev[at], ++steps;
    EXPECT_TRUE(at == 4 || at == 5);
  }
  EXPECT_EQ(fast_marching(s.V, s.F, vf, {{4, 0.0}}), fast_marching(s.V, s.F, vf, 4));
}
