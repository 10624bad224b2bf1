// Geodesic distance on a triangle mesh by fast marching (each triangle's
// update from a virtual planar source, unfolded across its known edge), which follows
// the surface much closer than paths along edges: on a remeshed proxy Dijkstra's edge
// paths run a few percent long, and by a different amount for each sampling.
#pragma once
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace meshrig {

// Per vertex: the triangles that hold it.
std::vector<std::vector<int>> vertex_faces(const Eigen::MatrixXi& F, Eigen::Index num_vertices);

// Distance from `source` to every vertex (infinity where not reached); with `previous`,
// each vertex's neighbour it was last reached from, nearer the source (-1 for the source
// and the vertices not reached), so that following it leads to the source. With `blocked`
// (#V, nonzero: not entered) the front goes around those vertices. Deterministic.
std::vector<double> fast_marching(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                  const std::vector<std::vector<int>>& vertex_faces, int source,
                                  std::vector<int>* previous = nullptr,
                                  const std::vector<char>* blocked = nullptr);

// The same from several sources, each at its own starting distance (a front that starts
// from a line across the surface: the distance from a plane near it).
std::vector<double> fast_marching(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                  const std::vector<std::vector<int>>& vertex_faces,
                                  const std::vector<std::pair<int, double>>& sources,
                                  std::vector<int>* previous = nullptr,
                                  const std::vector<char>* blocked = nullptr);

}  // namespace meshrig
