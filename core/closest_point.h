// Closest points on a triangle mesh: an axis-aligned bounding-box tree over its triangles.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

namespace meshrig {

// The distance from p to the segment a-b.
inline double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) {
  const Eigen::Vector3d e = b - a;
  const double ee = e.squaredNorm();
  const double t = ee > 0 ? std::clamp((p - a).dot(e) / ee, 0.0, 1.0) : 0.0;
  return (a + t * e - p).norm();
}

// The closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Precomputed tree for many closest-point queries on one mesh: O(#F log #F) to build, about
// O(log #F) per query near the surface. Exact (no approximation). Deterministic; thread-safe.
class ClosestPointTree {
 public:
  // @param[in] V  #V by 3 vertex positions
  // @param[in] F  #F by 3 triangles (indices into V); both are copied.
  ClosestPointTree(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

  // The closest point to p on the triangles, among those closer than sqrt(max_sq).
  // normal (optional): only triangles whose normal (counter-clockwise) has a positive dot
  // product with it count. hint (optional, a row of F): a triangle likely near p, to start
  // the search from (does not change the answer, only the speed).
  // @param[out] point  the closest point (unchanged if none)
  // @param[out] face   its triangle, a row of F; -1 if no triangle qualifies
  // @return the squared distance, or max_sq if none qualifies
  double closest(const Eigen::Vector3d& p, Eigen::Vector3d& point, int& face,
                 const Eigen::Vector3d* normal = nullptr, int hint = -1,
                 double max_sq = HUGE_VAL) const;

  int faces() const { return int(tris_.size()); }

 private:
  struct Tri {
    Eigen::Vector3d a, b, c, n;  // corners and the (unnormalized) normal
    double inv_n = 0;            // 1 / |n| (0 for a degenerate triangle)
    int id;                      // row of F
  };
  struct Node {
    Eigen::Vector3d lo, hi;     // bounding box of its triangles
    int begin = 0, end = 0;     // its triangles: tris_[begin, end)
    int left = -1, right = -1;  // children; -1 for a leaf
  };
  int build(std::vector<int>& order, const std::vector<Eigen::Vector3d>& lo,
            const std::vector<Eigen::Vector3d>& hi, const std::vector<Eigen::Vector3d>& centre,
            int begin, int end);

  std::vector<Tri> tris_;    // in tree order
  std::vector<int> slot_;    // row of F -> index in tris_
  std::vector<Node> nodes_;  // nodes_[0] is the root
};

}  // namespace meshrig
