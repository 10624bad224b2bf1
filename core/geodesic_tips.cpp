#include "core/geodesic_tips.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/edge_graph.h"
#include "core/error.h"
#include "core/fast_marching.h"
#include "core/union_find.h"

namespace meshrig {

std::vector<GeodesicTip> geodesic_tips(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const GeodesicTipsOptions& opt) {
  return geodesic_tips(V, edge_graph(V, F), opt, &F);
}

namespace {

// The vertex nearest the mean of the tip's top: the vertices joined to it through vertices
// whose AGD is within min(plateau, persistence) of the tip's.
int plateau_centre(const Eigen::MatrixXd& V, const EdgeGraph& graph, const std::vector<double>& agd,
                   const GeodesicTip& tip, double plateau) {
  const double floor = agd[tip.vertex] - std::min(plateau, tip.persistence);
  std::vector<int> top = {tip.vertex};
  std::vector<char> in(V.rows(), 0);
  in[tip.vertex] = 1;
  for (size_t i = 0; i < top.size(); ++i)
    for (auto [u, length] : graph[top[i]])
      if (!in[u] && agd[u] >= floor) in[u] = 1, top.push_back(u);
  Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
  for (int v : top) mean += V.row(v);
  mean /= double(top.size());
  int best = tip.vertex;
  for (int v : top)
    if ((V.row(v) - mean).squaredNorm() < (V.row(best) - mean).squaredNorm()) best = v;
  return best;
}

}  // namespace

std::vector<GeodesicTip> geodesic_tips(const Eigen::MatrixXd& V, const EdgeGraph& graph,
                                       const GeodesicTipsOptions& opt, const Eigen::MatrixXi* F) {
  const int n = int(V.rows());
  std::vector<GeodesicTip> tips;
  if (n == 0) return tips;
  if (opt.fast_marching && !F)
    throw Error(ErrorCode::internal, "geodesic_tips: fast_marching needs the faces");
  std::vector<std::vector<int>> faces;  // per vertex, for fast marching
  if (opt.fast_marching) faces = vertex_faces(*F, n);
  // AGD over farthest-point sources, starting from the vertex farthest from the centroid.
  const Eigen::RowVector3d centroid = V.colwise().mean();
  int src = 0;
  for (int v = 1; v < n; ++v)
    if ((V.row(v) - centroid).squaredNorm() > (V.row(src) - centroid).squaredNorm()) src = v;
  const int k = std::max(opt.sources, 1);
  std::vector<double> agd(n, 0.0), nearest(n, std::numeric_limits<double>::infinity());
  for (int s = 0; s < k; ++s) {
    const std::vector<double> d =
        opt.fast_marching ? fast_marching(V, *F, faces, src) : shortest_paths(graph, src);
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
        if (p >= opt.min_persistence) tips.push_back({top[r], p, top[r]});
      }
    const int keep = top[best];
    for (int r : roots) uf.unite(r, v);
    top[uf.find(v)] = keep;
  }
  // Each component's highest maximum never dies.
  for (int v = 0; v < n; ++v)
    if (uf.find(v) == v) tips.push_back({top[v], std::numeric_limits<double>::infinity(), top[v]});
  if (opt.plateau > 0)
    for (GeodesicTip& t : tips) t.centre = plateau_centre(V, graph, agd, t, opt.plateau);
  std::sort(tips.begin(), tips.end(), [](const GeodesicTip& a, const GeodesicTip& b) {
    return a.persistence > b.persistence || (a.persistence == b.persistence && a.vertex < b.vertex);
  });
  return tips;
}

}  // namespace meshrig
