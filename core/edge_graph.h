// Internal: a mesh's (or curve's) edge graph with edge lengths, and Dijkstra over it.
#pragma once
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace meshrig {

// Per vertex: its neighbours and the lengths of the edges to them.
using EdgeGraph = std::vector<std::vector<std::pair<int, double>>>;

// The edges of the triangles F over the positions V, each once per direction.
EdgeGraph edge_graph(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

// Shortest-path distance along edges from `source` to every vertex (infinity where not
// reached); with `previous`, each vertex's predecessor on its path (-1 for the source and
// the vertices not reached). Ties go to the vertex of lower index, so results are
// deterministic. With `blocked` (#V, nonzero: not entered), paths avoid those vertices.
std::vector<double> shortest_paths(const EdgeGraph& graph, int source,
                                   std::vector<int>* previous = nullptr,
                                   const std::vector<char>* blocked = nullptr);

}  // namespace meshrig
