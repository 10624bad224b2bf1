#include "core/closest_point.h"

#include <algorithm>
#include <array>

#include <Eigen/Geometry>

namespace meshrig {

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (!(denom > 0)) return a;  // degenerate triangle: its corners were tried above
  return a + ab * (vb / denom) + ac * (vc / denom);
}

namespace {

constexpr int kLeafSize = 4;

double box_sq_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                       const Eigen::Vector3d& hi) {
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = p[k] < lo[k] ? lo[k] - p[k] : p[k] > hi[k] ? p[k] - hi[k] : 0.0;
    s += d * d;
  }
  return s;
}

}  // namespace

ClosestPointTree::ClosestPointTree(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  const int nf = int(F.rows());
  std::vector<Eigen::Vector3d> lo(nf), hi(nf), centre(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    lo[f] = a.cwiseMin(b).cwiseMin(c);
    hi[f] = a.cwiseMax(b).cwiseMax(c);
    centre[f] = a + b + c;
  }
  std::vector<int> order(nf);
  for (int f = 0; f < nf; ++f) order[f] = f;
  nodes_.reserve(size_t(nf) + 1);  // leaves hold 2 to 4 triangles
  if (nf > 0) build(order, lo, hi, centre, 0, nf);
  tris_.resize(nf);
  slot_.resize(nf);
  for (int i = 0; i < nf; ++i) {
    const int f = order[i];
    Tri& t = tris_[i];
    t.a = V.row(F(f, 0)).transpose();
    t.b = V.row(F(f, 1)).transpose();
    t.c = V.row(F(f, 2)).transpose();
    t.n = (t.b - t.a).cross(t.c - t.a);
    const double len = t.n.norm();
    t.inv_n = len > 0 ? 1 / len : 0.0;
    t.id = f;
    slot_[f] = i;
  }
}

// Splits order[begin, end) at the median centroid along the longest axis of the centroids'
// box (ties by row of F, so the tree does not depend on the sort's internals).
int ClosestPointTree::build(std::vector<int>& order, const std::vector<Eigen::Vector3d>& lo,
                            const std::vector<Eigen::Vector3d>& hi,
                            const std::vector<Eigen::Vector3d>& centre, int begin, int end) {
  const int id = int(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d blo = lo[order[begin]], bhi = hi[order[begin]];
  Eigen::Vector3d clo = centre[order[begin]], chi = clo;
  for (int i = begin + 1; i < end; ++i) {
    const int f = order[i];
    blo = blo.cwiseMin(lo[f]);
    bhi = bhi.cwiseMax(hi[f]);
    clo = clo.cwiseMin(centre[f]);
    chi = chi.cwiseMax(centre[f]);
  }
  nodes_[id].lo = blo;
  nodes_[id].hi = bhi;
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin <= kLeafSize) return id;
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](int x, int y) {
                     const double cx = centre[x][axis], cy = centre[y][axis];
                     return cx != cy ? cx < cy : x < y;
                   });
  const int left = build(order, lo, hi, centre, begin, mid);
  const int right = build(order, lo, hi, centre, mid, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

double ClosestPointTree::closest(const Eigen::Vector3d& p, Eigen::Vector3d& point, int& face,
                                 const Eigen::Vector3d* normal, int hint, double max_sq) const {
  face = -1;
  double best = max_sq;
  auto consider = [&](const Tri& t) {
    if (normal && !(t.n.dot(*normal) > 0)) return;
    const double plane = (p - t.a).dot(t.n) * t.inv_n;  // the point is at least this far
    if (plane * plane > best) return;
    const Eigen::Vector3d q = closest_point_on_triangle(p, t.a, t.b, t.c);
    const double d = (q - p).squaredNorm();
    if (d < best || (d == best && face >= 0 && t.id < face)) {
      best = d;
      point = q;
      face = t.id;
    }
  };
  if (nodes_.empty()) return best;
  if (hint >= 0 && hint < int(slot_.size())) consider(tris_[slot_[hint]]);
  std::array<int, 128> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_sq_distance(p, n.lo, n.hi) > best) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) consider(tris_[i]);
      continue;
    }
    const double dl = box_sq_distance(p, nodes_[n.left].lo, nodes_[n.left].hi);
    const double dr = box_sq_distance(p, nodes_[n.right].lo, nodes_[n.right].hi);
    // The nearer child is searched first (pushed last).
    if (dl <= dr) {
      if (dr <= best) stack[top++] = n.right;
      if (dl <= best) stack[top++] = n.left;
    } else {
      if (dl <= best) stack[top++] = n.left;
      if (dr <= best) stack[top++] = n.right;
    }
  }
  return best;
}

}  // namespace meshrig
