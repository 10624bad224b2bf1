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
};

struct GeodesicTip {
  int vertex;
  double persistence;  // infinity for the highest maximum
  int centre;          // the vertex nearest the mean of its top (plateau); vertex when off
};

// Over the edge graph of (V, F); the tips in order of decreasing persistence (then vertex).
std::vector<GeodesicTip> geodesic_tips(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const GeodesicTipsOptions& options = {});
// The same over a caller's edge_graph(V, F).
std::vector<GeodesicTip> geodesic_tips(const Eigen::MatrixXd& V, const EdgeGraph& graph,
                                       const GeodesicTipsOptions& options = {});

}  // namespace meshrig
