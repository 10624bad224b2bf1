#include "core/edge_graph.h"

#include <functional>
#include <limits>
#include <queue>

namespace meshrig {

EdgeGraph edge_graph(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  EdgeGraph graph(V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < b) {
        const double l = (V.row(a) - V.row(b)).norm();
        graph[a].push_back({b, l});
        graph[b].push_back({a, l});
      }
    }
  return graph;
}

std::vector<double> shortest_paths(const EdgeGraph& graph, int source, std::vector<int>* previous,
                                   const std::vector<char>* blocked) {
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
      if (du + l < d[v] && !(blocked && (*blocked)[v])) {
        d[v] = du + l;
        if (previous) (*previous)[v] = u;
        q.push({d[v], v});
      }
  }
  return d;
}

}  // namespace meshrig
