// GoogleTest assertions of the skeleton quality rules (tests/skeleton_quality.h), shared by
// the skeleton and resolution tests.
#pragma once
#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <string>

#include "tests/skeleton_quality.h"

namespace meshrig::quality {

// One tree: one root at 0, parents before children, unique non-empty names, finite positions.
inline void expect_tree(const Skeleton& s) {
  ASSERT_FALSE(s.joints.empty());
  EXPECT_EQ(s.joints[0].parent, -1);
  std::set<std::string> names;
  for (size_t j = 0; j < s.joints.size(); ++j) {
    if (j > 0) {
      EXPECT_GE(s.joints[j].parent, 0) << j;
      EXPECT_LT(s.joints[j].parent, int(j)) << j;
    }
    EXPECT_FALSE(s.joints[j].name.empty());
    EXPECT_TRUE(names.insert(s.joints[j].name).second) << s.joints[j].name;
    EXPECT_TRUE(s.joints[j].position.allFinite());
  }
}

// Every joint inside the mesh (V, F), at least 98% of the bone samples.
inline void expect_inside(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Skeleton& s) {
  WindingNumber wn(V, F);
  const InsideCheck c = check_inside(wn, s);
  EXPECT_EQ(c.outside_joints, 0);
  EXPECT_LE(c.outside_samples, 0.02 * c.samples) << c.outside_samples << " of " << c.samples;
}

// Asserts a leaf within 0.05 diagonals of every named extremity and at most 3 leaves
// beyond them; prints the distances and the unmatched leaves. The extremities and the
// diagonal are taken from mesh m.
inline void expect_extremities(const std::string& name, const Mesh& m, const Skeleton& s) {
  SCOPED_TRACE(name);
  const ExtremityCheck c = check_extremities(named_extremities(name, m), s, diagonal(m.V));
  const double diag = c.diagonal;
  for (size_t i = 0; i < c.named.size(); ++i) {
    const Extremity& e = c.named[i];
    std::printf("%s %s (%.4f, %.4f, %.4f): nearest leaf %.3f diagonals\n", name.c_str(),
                e.name.c_str(), e.point.x(), e.point.y(), e.point.z(), c.nearest_leaf[i] / diag);
    EXPECT_LT(c.nearest_leaf[i], 0.05 * diag) << e.name;
  }
  for (int j : c.beyond) {
    const Eigen::Vector3d& p = s.joints[j].position;
    std::printf("  leaf beyond the named: %s (%.4f, %.4f, %.4f)\n", s.joints[j].name.c_str(), p.x(),
                p.y(), p.z());
  }
  EXPECT_LE(c.leaves, c.named.size() + 3);
}

}  // namespace meshrig::quality
