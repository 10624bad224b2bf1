#include "core/fast_marching.h"

#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace meshrig {

std::vector<std::vector<int>> vertex_faces(const Eigen::MatrixXi& F, Eigen::Index num_vertices) {
  std::vector<std::vector<int>> vf(num_vertices);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) vf[F(f, k)].push_back(f);
  return vf;
}

namespace {

// The distance at c from a planar source at distance da from a and db from b, with the
// triangle unfolded across a-b; infinity when the source's straight line to c does not
// cross the edge a-b (then the edges' own updates hold).
double triangle_update(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                       double da, double db) {
  const double ab = (b - a).norm(), ac = (c - a).norm(), bc = (c - b).norm();
  const double inf = std::numeric_limits<double>::infinity();
  if (!(ab > 0)) return inf;
  // a at (0, 0), b at (ab, 0), c above the axis, the source below it.
  const double cx = (ac * ac - bc * bc + ab * ab) / (2 * ab);
  const double cy = std::sqrt(std::max(0.0, ac * ac - cx * cx));
  const double sx = (da * da - db * db + ab * ab) / (2 * ab);
  const double sy2 = da * da - sx * sx;
  if (!(sy2 >= 0) || !(cy > 0)) return inf;
  const double sy = -std::sqrt(sy2);
  const double x = sx + (cx - sx) * (-sy) / (cy - sy);  // where the line crosses the axis
  if (x < 0 || x > ab) return inf;
  return std::hypot(cx - sx, cy - sy);
}

}  // namespace

std::vector<double> fast_marching(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                  const std::vector<std::vector<int>>& vf, int source,
                                  std::vector<int>* previous, const std::vector<char>* blocked) {
  return fast_marching(V, F, vf, std::vector<std::pair<int, double>>{{source, 0.0}}, previous,
                       blocked);
}

std::vector<double> fast_marching(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                  const std::vector<std::vector<int>>& vf,
                                  const std::vector<std::pair<int, double>>& sources,
                                  std::vector<int>* previous, const std::vector<char>* blocked) {
  const int n = int(V.rows());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(n, inf);
  std::vector<int> prev(n, -1);
  std::vector<char> done(n, 0);
  auto open = [&](int v) { return !done[v] && !(blocked && (*blocked)[v]); };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (auto [v, dv] : sources)
    if (dv < d[v]) d[v] = dv, heap.push({dv, v});
  while (!heap.empty()) {
    auto [du, u] = heap.top();
    heap.pop();
    if (done[u] || du > d[u]) continue;
    done[u] = 1;
    const Eigen::Vector3d pu = V.row(u).transpose();
    for (int f : vf[u]) {
      for (int k = 0; k < 3; ++k) {
        const int c = F(f, k);
        if (c == u || !open(c)) continue;
        const int b = F(f, 0) + F(f, 1) + F(f, 2) - u - c;
        const Eigen::Vector3d pc = V.row(c).transpose();
        double t = du + (pc - pu).norm();
        int from = u;
        if (done[b]) {  // both other corners known: the update across their edge
          const Eigen::Vector3d pb = V.row(b).transpose();
          const double s = triangle_update(pu, pb, pc, du, d[b]);
          if (s < t) {
            t = s;
            if (d[b] + (pc - pb).norm() < du + (pc - pu).norm()) from = b;
          }
        }
        if (t < d[c]) {
          d[c] = t;
          prev[c] = from;
          heap.push({t, c});
        }
      }
    }
  }
  if (previous) *previous = std::move(prev);
  return d;
}

}  // namespace meshrig
