// Geodesic tips: the ends of a mesh's protrusions, as the maxima of the average geodesic
// distance (AGD, Zhang et al. 2005) that persist (0-dimensional persistence of its
// superlevel sets: a maximum's persistence is how far AGD falls from it before its
// region meets the region of a higher maximum; the highest maximum's is infinite).
#pragma once
#include <vector>

#include <Eigen/Core>

#include "core/edge_graph.h"

namespace meshrig {

struct GeodesicTipsOptions {
  int sources = 16;              // AGD is averaged over this many farthest-point sources
  double min_persistence = 0.1;  // in the units of V (the pipeline's: bounding-box diagonals)
  // 0: off. Else each tip's `centre` is the vertex nearest the mean of its top: the vertices
  // joined to it through vertices whose AGD is within min(plateau, persistence) of its own.
  // On a broad, flat end the maximum itself wanders with the sampling; that mean does not.
  double plateau = 0.0;
  // AGD from fast-marching distances (core/fast_marching) instead of Dijkstra along the
  // edges, whose paths run long by an amount that depends on the sampling: cow's mirrored
  // ears get 0.056 and 0.048 as read. Needs the faces (the (V, F) overload).
  bool fast_marching = false;
};

struct GeodesicTip {
  int vertex;
  double persistence;  // infinity for the highest maximum
  int centre;          // the vertex nearest the mean of its top (plateau); vertex when off
};

// Over (V, F), along its edges or marched (options.fast_marching); the tips in order of
// decreasing persistence (then vertex).
std::vector<GeodesicTip> geodesic_tips(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const GeodesicTipsOptions& options = {});
// The same over a caller's edge_graph(V, F); F (required with options.fast_marching, else
// unused) its faces.
std::vector<GeodesicTip> geodesic_tips(const Eigen::MatrixXd& V, const EdgeGraph& graph,
                                       const GeodesicTipsOptions& options = {},
                                       const Eigen::MatrixXi* F = nullptr);

}  // namespace meshrig
