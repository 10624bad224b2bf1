// meshrig's own mesh type: what intake hands to every later stage.
#pragma once
#include <Eigen/Core>
#include <cstddef>

namespace meshrig {

// A triangle mesh as read, plus its welded form for the geometry stages.
struct Mesh {
  // #input_V by 3 positions, exactly as in the file, in file order.
  Eigen::MatrixXd input_V;
  // #input_F by 3 triangles over input vertex indices (polygons triangulated,
  // zero-area faces dropped). Exports write these.
  Eigen::MatrixXi input_F;
  // #V by 3 welded positions (identical positions merged, unreferenced dropped).
  Eigen::MatrixXd V;
  // #F by 3 triangles over welded indices; row i corresponds to input_F row i. Rows
  // after #input_F (and rows of V no input vertex maps to) were added by hole filling.
  Eigen::MatrixXi F;
  // #input_V: welded index of each input vertex, or -1 if it is unreferenced.
  Eigen::VectorXi input_to_welded;
  // What hole filling (core/fill_holes.h) closed: holes and their boundary edges.
  std::size_t holes_filled = 0, hole_edges_filled = 0;
};

}  // namespace meshrig
