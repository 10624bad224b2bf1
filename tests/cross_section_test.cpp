#include "core/cross_section.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

using namespace meshrig;

namespace {

// A closed tube of radius r along x from x0 to x1, centred at (0, cy, cz): `around` vertices
// per ring, `rings` rings, a fan cap at each end; appended to (V, F), outward oriented.
void add_tube(Eigen::MatrixXd& V, Eigen::MatrixXi& F, double cy, double cz, double r, double x0,
              double x1, int around = 24, int rings = 21) {
  const int base = int(V.rows());
  const int nv = around * rings + 2, nf = 2 * around * (rings - 1) + 2 * around;
  V.conservativeResize(base + nv, 3);
  F.conservativeResize(F.rows() + nf, 3);
  int f = int(F.rows()) - nf;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < around; ++j) {
      const double a = 2 * M_PI * j / around, x = x0 + (x1 - x0) * i / (rings - 1);
      V.row(base + i * around + j) << x, cy + r * std::cos(a), cz + r * std::sin(a);
    }
  const int first = base + around * rings, last = first + 1;
  V.row(first) << x0, cy, cz;
  V.row(last) << x1, cy, cz;
  auto at = [&](int i, int j) { return base + i * around + (j % around); };
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < around; ++j) {
      F.row(f++) << at(i, j), at(i + 1, j), at(i + 1, j + 1);
      F.row(f++) << at(i, j), at(i + 1, j + 1), at(i, j + 1);
    }
  for (int j = 0; j < around; ++j) {
    F.row(f++) << first, at(0, j), at(0, j + 1);
    F.row(f++) << last, at(rings - 1, j + 1), at(rings - 1, j);
  }
}

}  // namespace

// An oblique cut of a tube still has its centroid on the axis, wherever in the
// cross-section the plane's point lies.
TEST(CrossSection, ObliqueCutOfATubeCentresOnItsAxis) {
  Eigen::MatrixXd V(0, 3);
  Eigen::MatrixXi F(0, 3);
  add_tube(V, F, 0, 0, 1, 0, 10);
  const Eigen::Vector3d p(4.3, 0.5, -0.3), u = Eigen::Vector3d(1, 0.4, 0.2).normalized();
  Eigen::Vector3d c;
  ASSERT_TRUE(section_centroid(V, F, p, u, c));
  EXPECT_NEAR(c.y(), 0, 0.01);
  EXPECT_NEAR(c.z(), 0, 0.01);
  EXPECT_NEAR((c - p).dot(u), 0, 1e-9);  // on the plane
}

// Of two tubes the plane cuts, the one around the point; a point in neither: false.
TEST(CrossSection, TakesTheLoopAroundThePoint) {
  Eigen::MatrixXd V(0, 3);
  Eigen::MatrixXi F(0, 3);
  add_tube(V, F, 0, 0, 1, 0, 10);
  add_tube(V, F, 3, 0, 0.5, 0, 10);
  Eigen::Vector3d c;
  ASSERT_TRUE(section_centroid(V, F, {5, 3.2, 0.1}, {1, 0, 0}, c));
  EXPECT_NEAR(c.y(), 3, 0.01);
  EXPECT_NEAR(c.z(), 0, 0.01);
  ASSERT_TRUE(section_centroid(V, F, {5, -0.6, 0.2}, {1, 0, 0}, c));
  EXPECT_NEAR(c.y(), 0, 0.01);
  EXPECT_FALSE(section_centroid(V, F, {5, 1.8, 0}, {1, 0, 0}, c));  // between them
  EXPECT_FALSE(section_centroid(V, F, {12, 0, 0}, {1, 0, 0}, c));   // beyond the ends
}

// The mesh edges the loop around the point crosses: those of that tube only, each from the
// side u points to; a ring of 24 quads is crossed on 48 edges (24 along, 24 diagonals).
TEST(CrossSection, EdgesOfTheLoopAroundThePoint) {
  Eigen::MatrixXd V(0, 3);
  Eigen::MatrixXi F(0, 3);
  add_tube(V, F, 0, 0, 1, 0, 10);
  add_tube(V, F, 3, 0, 0.5, 0, 10);
  std::vector<std::pair<int, int>> edges;
  ASSERT_TRUE(section_edges(V, F, {5.25, 3.1, 0}, {1, 0, 0}, edges));
  EXPECT_EQ(edges.size(), 48u);
  for (auto [a, b] : edges) {
    EXPECT_GT(V(a, 0), 5.25);
    EXPECT_LT(V(b, 0), 5.25);
    EXPECT_NEAR(V(a, 1), 3, 0.6);
    EXPECT_NEAR(V(b, 1), 3, 0.6);
  }
  ASSERT_TRUE(section_edges(V, F, {5.25, 0, 0}, {-1, 0, 0}, edges));
  EXPECT_EQ(edges.size(), 48u);
  for (auto [a, b] : edges) EXPECT_LT(V(a, 0), 5.25);
  EXPECT_FALSE(section_edges(V, F, {5.25, 1.8, 0}, {1, 0, 0}, edges));
}
