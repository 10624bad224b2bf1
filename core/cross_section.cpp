#include "core/cross_section.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace meshrig {

namespace {

// The smallest loop of the plane's cut around p: its centroid and the mesh edges it
// crosses (each as its vertex on the side u points to, then the other). False as above.
bool smallest_loop(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& p,
                   const Eigen::Vector3d& u, Eigen::Vector3d& out,
                   std::vector<std::pair<int, int>>* edges) {
  std::vector<double> side(V.rows());
  for (int v = 0; v < V.rows(); ++v) side[v] = (V.row(v).transpose() - p).dot(u);
  auto above = [&](int v) { return side[v] >= 0; };
  std::map<std::pair<int, int>, int> crossing;  // mesh edge -> cut point
  std::vector<Eigen::Vector3d> point;
  std::vector<std::vector<int>> link;  // per cut point: the cut points it joins (two)
  std::vector<std::pair<int, int>> edge;  // per cut point: its mesh edge, the side above first
  auto cut = [&](int a, int b) {
    if (a > b) std::swap(a, b);
    auto [it, added] = crossing.try_emplace({a, b}, int(point.size()));
    if (added) {
      const double t = side[a] / (side[a] - side[b]);
      point.push_back(V.row(a).transpose() + t * (V.row(b) - V.row(a)).transpose());
      link.emplace_back();
      edge.push_back(above(a) ? std::make_pair(a, b) : std::make_pair(b, a));
    }
    return it->second;
  };
  for (int f = 0; f < F.rows(); ++f) {
    std::vector<int> ends;
    for (int c = 0; c < 3; ++c)
      if (above(F(f, c)) != above(F(f, (c + 1) % 3)))
        ends.push_back(cut(F(f, c), F(f, (c + 1) % 3)));
    if (ends.empty()) continue;
    link[ends[0]].push_back(ends[1]);  // a triangle is crossed on no edge or on two
    link[ends[1]].push_back(ends[0]);
  }
  for (const auto& l : link)
    if (l.size() != 2) return false;
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  std::vector<char> used(point.size(), 0);
  double smallest = std::numeric_limits<double>::infinity();
  for (size_t start = 0; start < point.size(); ++start) {
    if (used[start]) continue;
    std::vector<Eigen::Vector2d> loop;  // in the plane, around p
    std::vector<int> members;
    for (int prev = -1, at = int(start); !used[at];) {
      used[at] = 1;
      members.push_back(at);
      loop.push_back({(point[at] - p).dot(e1), (point[at] - p).dot(e2)});
      const int next = link[at][0] != prev ? link[at][0] : link[at][1];
      prev = at, at = next;
    }
    double area2 = 0, cx = 0, cy = 0;  // twice the signed area; centroid sums
    bool around = false;               // p inside (crossing parity of a ray along +e1)
    for (size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector2d& a = loop[i];
      const Eigen::Vector2d& b = loop[(i + 1) % loop.size()];
      const double c = a.x() * b.y() - b.x() * a.y();
      area2 += c, cx += (a.x() + b.x()) * c, cy += (a.y() + b.y()) * c;
      if ((a.y() > 0) != (b.y() > 0) && a.x() - a.y() * (b.x() - a.x()) / (b.y() - a.y()) > 0)
        around = !around;
    }
    if (!around || area2 == 0 || !(std::abs(area2) < smallest)) continue;
    smallest = std::abs(area2);
    out = p + (cx / (3 * area2)) * e1 + (cy / (3 * area2)) * e2;
    if (edges) {
      edges->clear();
      for (int m : members) edges->push_back(edge[m]);
    }
  }
  return std::isfinite(smallest);
}

}  // namespace

bool section_centroid(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& u, Eigen::Vector3d& out) {
  return smallest_loop(V, F, p, u, out, nullptr);
}

bool section_edges(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& p,
                   const Eigen::Vector3d& u, std::vector<std::pair<int, int>>& edges) {
  Eigen::Vector3d c;
  return smallest_loop(V, F, p, u, c, &edges);
}

}  // namespace meshrig
