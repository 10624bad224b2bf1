// Cross-sections of a closed triangle mesh by a plane.
#pragma once
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace meshrig {

// The area centroid of the cross-section of the closed mesh (V, F) by the plane through p
// normal to the unit vector u: of the loops the plane cuts, the smallest one around p.
// False when p lies in none, or the cut is not a set of closed loops.
// O(#V + #F log #F).
bool section_centroid(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& u, Eigen::Vector3d& out);

// The mesh edges that loop crosses, each as (its vertex on the side u points to, the other).
bool section_edges(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& p,
                   const Eigen::Vector3d& u, std::vector<std::pair<int, int>>& edges);

}  // namespace meshrig
