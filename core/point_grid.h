// Nearest-point queries over a fixed set of points: a uniform grid of cubic cells.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace meshrig {

class PointGrid {
 public:
  // @param[in] P     #P by 3 points (kept by reference: P must outlive the grid)
  // @param[in] cell  edge length of a cell (> 0); at most 1024 cells along an axis
  PointGrid(const Eigen::MatrixXd& P, double cell) : P_(P), cell_(cell) {
    lo_ = P.rows() ? Eigen::Vector3d(P.colwise().minCoeff().transpose()) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d hi =
        P.rows() ? Eigen::Vector3d(P.colwise().maxCoeff().transpose()) : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      dim_[k] = std::max(1, std::min(1024, int(std::floor((hi[k] - lo_[k]) / cell_)) + 1));
    start_.assign(size_t(dim_[0]) * dim_[1] * dim_[2] + 1, 0);
    std::vector<size_t> of(P.rows());
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      of[i] = id(coord(P(i, 0), 0), coord(P(i, 1), 1), coord(P(i, 2), 2));
      ++start_[of[i] + 1];
    }
    for (size_t c = 0; c + 1 < start_.size(); ++c) start_[c + 1] += start_[c];
    items_.resize(P.rows());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (Eigen::Index i = 0; i < P.rows(); ++i) items_[fill[of[i]]++] = int(i);
  }

  // The row of P nearest to q among those for which accept(row) holds, if it lies within
  // max_dist of q; -1 otherwise. Exact; ties go to the lower row.
  template <class Accept>
  int nearest(const Eigen::Vector3d& q, Accept accept,
              double max_dist = std::numeric_limits<double>::infinity()) const {
    const int cx = coord(q[0], 0), cy = coord(q[1], 1), cz = coord(q[2], 2);
    const int max_ring = std::max({dim_[0], dim_[1], dim_[2]});
    double best_d = std::numeric_limits<double>::infinity();
    int best = -1;
    for (int r = 0; r <= max_ring; ++r) {  // shells of cells around q's cell
      for (int z = cz - r; z <= cz + r; ++z) {
        if (z < 0 || z >= dim_[2]) continue;
        for (int y = cy - r; y <= cy + r; ++y) {
          if (y < 0 || y >= dim_[1]) continue;
          const bool shell_yz = z == cz - r || z == cz + r || y == cy - r || y == cy + r;
          for (int x = cx - r; x <= cx + r; x += (shell_yz || r == 0) ? 1 : 2 * r) {
            if (x < 0 || x >= dim_[0]) continue;
            const size_t c = id(x, y, z);
            for (int s = start_[c]; s < start_[c + 1]; ++s) {
              const int j = items_[s];
              const double d = (P_.row(j).transpose() - q).squaredNorm();
              if ((d < best_d || (d == best_d && j < best)) && accept(j)) {
                best_d = d;
                best = j;
              }
            }
          }
        }
      }
      // Points not yet seen are at least r cells away (q lies in its cell, or outside the
      // grid, which only makes them farther).
      const double seen = r * cell_;
      if (best >= 0 && best_d <= seen * seen) break;
      if (seen >= max_dist) break;
    }
    return best >= 0 && best_d <= max_dist * max_dist ? best : -1;
  }

 private:
  int coord(double x, int k) const {
    return std::clamp(int(std::floor((x - lo_[k]) / cell_)), 0, dim_[k] - 1);
  }
  size_t id(int x, int y, int z) const { return (size_t(z) * dim_[1] + y) * dim_[0] + x; }

  const Eigen::MatrixXd& P_;
  double cell_;
  Eigen::Vector3d lo_;
  int dim_[3] = {1, 1, 1};
  std::vector<int> start_, items_;
};

}  // namespace meshrig
