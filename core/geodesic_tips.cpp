#include "core/geodesic_tips.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>

#include "core/union_find.h"

namespace meshrig {

std::vector<double> edge_geodesic(const std::vector<std::vector<std::pair<int, double>>>& graph,
                                  int source, std::vector<int>* previous) {
  std::vector<double> d(graph.size(), std::numeric_limits<double>::infinity());
  if (previous) previous->assign(graph.size(), -1);
  using Q = std::pair<double, int>;
  std::priority_queue<Q, std::vector<Q>, std::greater<Q>> q;
  d[source] = 0;
  q.push({0.0, source});
  while (!q.empty()) {
    auto [du, u] = q.top();
    q.pop();
    if (du > d[u]) continue;
    for (auto [v, l] : graph[u])
      if (du + l < d[v]) {
        d[v] = du + l;
        if (previous) (*previous)[v] = u;
        q.push({d[v], v});
      }
  }
  return d;
}

std::vector<GeodesicTip> geodesic_tips(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const GeodesicTipsOptions& opt) {
  const int n = int(V.rows());
  std::vector<GeodesicTip> tips;
  if (n == 0) return tips;
  std::vector<std::vector<std::pair<int, double>>> graph(n);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < b) {
        const double l = (V.row(a) - V.row(b)).norm();
        graph[a].push_back({b, l});
        graph[b].push_back({a, l});
      }
    }
  // AGD over farthest-point sources, starting from the vertex farthest from the centroid.
  const Eigen::RowVector3d centroid = V.colwise().mean();
  int src = 0;
  for (int v = 1; v < n; ++v)
    if ((V.row(v) - centroid).squaredNorm() > (V.row(src) - centroid).squaredNorm()) src = v;
  const int k = std::max(opt.sources, 1);
  std::vector<double> agd(n, 0.0), nearest(n, std::numeric_limits<double>::infinity());
  for (int s = 0; s < k; ++s) {
    const std::vector<double> d = edge_geodesic(graph, src);
    for (int v = 0; v < n; ++v) {
      if (std::isfinite(d[v])) agd[v] += d[v] / k;
      nearest[v] = std::min(nearest[v], d[v]);
    }
    src = int(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
  }
  // Superlevel-set persistence: vertices from the highest AGD down; a vertex joining two
  // regions ends the one with the lower maximum.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return agd[a] > agd[b] || (agd[a] == agd[b] && a < b); });
  UnionFind uf(n);
  std::vector<char> seen(n, 0);
  std::vector<int> top(n, -1);  // per region root: its maximum
  for (int v : order) {
    seen[v] = 1;
    top[v] = v;
    std::vector<int> roots;
    for (auto [u, l] : graph[v])
      if (seen[u]) {
        const int r = uf.find(u);
        if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
      }
    if (roots.empty()) continue;
    int best = roots[0];
    for (int r : roots)
      if (agd[top[r]] > agd[top[best]] || (agd[top[r]] == agd[top[best]] && top[r] < top[best]))
        best = r;
    for (int r : roots)
      if (r != best) {
        const double p = agd[top[r]] - agd[v];
        if (p >= opt.min_persistence) tips.push_back({top[r], p});
      }
    const int keep = top[best];
    for (int r : roots) uf.unite(r, v);
    top[uf.find(v)] = keep;
  }
  // Each component's highest maximum never dies.
  for (int v = 0; v < n; ++v)
    if (uf.find(v) == v) tips.push_back({top[v], std::numeric_limits<double>::infinity()});
  std::sort(tips.begin(), tips.end(), [](const GeodesicTip& a, const GeodesicTip& b) {
    return a.persistence > b.persistence || (a.persistence == b.persistence && a.vertex < b.vertex);
  });
  return tips;
}

}  // namespace meshrig
