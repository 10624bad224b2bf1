#include "core/fit_detail.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "core/cross_section.h"

namespace meshrig::fit_detail {

namespace {

// Where an end branch's band chain ends: of the surface vertices d reaches, the one nearest
// the branch's top, or (radii > 0) among the vertices within `radii` times that distance of
// the top, the one whose geodesic distance d is nearest the area-weighted mean of theirs.
int chain_top_vertex(const Surface& S, const std::vector<double>& d, const Eigen::Vector3d& top,
                     double radii) {
  // The nearest vertex the paths reach: a rerouted path may block the one nearest the top.
  const int nearest = S.nearest(top, [&](int v) { return std::isfinite(d[v]); });
  if (nearest < 0) return S.nearest(top);
  if (!(radii > 0)) return nearest;
  const double r = radii * (S.V.row(nearest).transpose() - top).norm();
  std::vector<int> near;
  double sum = 0, area = 0;
  for (int v = 0; v < S.V.rows(); ++v)
    if ((S.V.row(v).transpose() - top).norm() <= r && std::isfinite(d[v]))
      near.push_back(v), sum += S.va[v] * d[v], area += S.va[v];
  if (!(area > 0)) return nearest;
  const double mean = sum / area;
  int best = nearest;
  for (int v : near)
    if (std::abs(d[v] - mean) < std::abs(d[best] - mean)) best = v;
  return best;
}

// Per joint: the child of `top` whose subtree holds it (-1: none, the joint is not below top).
std::vector<int> subtree_below(const Work& k, int top) {
  const int n = int(k.pos.size());
  std::vector<int> branch(n, -2);  // -2: not known yet
  for (int j = 0; j < n; ++j) {
    std::vector<int> path;
    int r = -1;
    for (int x = j;; x = k.parent[x]) {
      if (branch[x] != -2) {
        r = branch[x];
        break;
      }
      path.push_back(x);
      if (k.parent[x] == top) {
        r = x;
        break;
      }
      if (x == top || k.parent[x] < 0) break;
    }
    for (int x : path) branch[x] = r;
  }
  return branch;
}

// The length of the tree's path between joints a and b, along the bones.
double tree_path_length(const Work& k, int a, int b) {
  std::vector<double> up(k.pos.size(), -1);  // a and its ancestors: the length up from a
  double length = 0;
  for (int x = a; x >= 0; x = k.parent[x]) {
    up[x] = length;
    if (k.parent[x] >= 0) length += (k.pos[x] - k.pos[k.parent[x]]).norm();
  }
  length = 0;
  for (int x = b; x >= 0; x = k.parent[x]) {
    if (up[x] >= 0) return length + up[x];
    if (k.parent[x] >= 0) length += (k.pos[x] - k.pos[k.parent[x]]).norm();
  }
  return std::numeric_limits<double>::infinity();
}

// chain_cut_radii: whether `leaf` is an end of a loop's cut: its mesh region borders the
// region of another leaf, and the tree's path between the two is at least chain_cut_radii
// times the larger of their region radii (around the loop, not across a junction).
bool at_loop_cut(const Surface& S, const Eigen::VectorXi& vertex_joint, const Work& k,
                 const std::vector<int>& nchild, const std::vector<double>& radius, int leaf,
                 const FitOptions& opt) {
  const int n = int(radius.size());
  std::vector<char> checked(n, 0);
  for (int v = 0; v < S.V.rows(); ++v) {
    if (vertex_joint[v] != leaf) continue;
    for (int u : S.nb[v]) {
      const int j = vertex_joint[u];
      if (j < 0 || j >= n || j == leaf || nchild[j] != 0 || k.gone[j] || checked[j]) continue;
      checked[j] = 1;
      if (tree_path_length(k, leaf, j) >= opt.chain_cut_radii * std::max(radius[leaf], radius[j]))
        return true;
    }
  }
  return false;
}

}  // namespace

// The centroid of the band of the surface at geodesic distance t (within h) from the
// source of d, grown from vertex `start` (the band's piece there, not its other parts).
Eigen::Vector3d band_centroid(const Surface& S, const std::vector<double>& d, int start, double t,
                              double h, std::vector<char>& seen) {
  std::vector<int> band = {start};
  seen[start] = 1;
  for (size_t q = 0; q < band.size(); ++q)
    for (int u : S.nb[band[q]])
      if (!seen[u] && std::abs(d[u] - t) <= h) seen[u] = 1, band.push_back(u);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double a = 0;
  for (int v : band) c += S.va[v] * S.V.row(v).transpose(), a += S.va[v], seen[v] = 0;
  return a > 0 ? Eigen::Vector3d(c / a) : Eigen::Vector3d(S.V.row(start).transpose());
}

// The shortest path from v back to the source of prev (v first).
std::vector<int> path_to_source(const std::vector<int>& prev, int v) {
  std::vector<int> path = {v};
  while (prev[path.back()] >= 0) path.push_back(prev[path.back()]);
  return path;
}

// The vertex of `path` whose distance d is nearest t (the first such).
int nearest_on_path(const std::vector<int>& path, const std::vector<double>& d, double t) {
  int best = path.front();
  for (int v : path)
    if (std::abs(d[v] - t) < std::abs(d[best] - t)) best = v;
  return best;
}

// Joints between `top` and `leaf` on the surface bands of d (geodesic distance from a vertex
// at the leaf's end; prev: its shortest-path tree): joint i (i = 0 next to the leaf) at the
// centroid of the band of width 2h around distance ts[i], the band taken from the shortest
// path from top_vertex (the vertex at the top's end); on the straight line leaf-top, at
// ts[i] over top_vertex's distance (evenly when that is 0), where that centroid is not inside
// by the margin (with `shallow`: not inside at all; the fit moves shallow joints in later,
// and on a thin curved horn the line is far off).
std::vector<Eigen::Vector3d> band_joints(const Surface& S, const WindingNumber& w,
                                         const std::vector<double>& d, const std::vector<int>& prev,
                                         int top_vertex, const Eigen::Vector3d& top,
                                         const Eigen::Vector3d& leaf, const std::vector<double>& ts,
                                         double h, bool shallow) {
  const std::vector<int> path = path_to_source(prev, top_vertex);
  const double D = d[path.front()];
  std::vector<char> seen(S.V.rows(), 0);
  std::vector<Eigen::Vector3d> out(ts.size());
  for (size_t i = 0; i < ts.size(); ++i) {
    const double t = ts[i];
    const Eigen::Vector3d mid = band_centroid(S, d, nearest_on_path(path, d, t), t, h, seen);
    const double f = D > 0 && std::isfinite(D) ? std::min(t / D, 1.0) : (i + 1.0) / (ts.size() + 1);
    const bool in = shallow ? is_inside(w, mid) : deep_inside(w, mid, S.margin());
    out[i] = in ? mid : Eigen::Vector3d(leaf + f * (top - leaf));
  }
  return out;
}

// chain_spacing: each end branch's interior joints are replaced by joints at the band
// centroids of the geodesic distance from the leaf's nearest surface vertex, at multiples of
// chain_spacing up to chain_top_gap spacings short of the branch top (intrinsic, so the same
// for any sampling of the same surface); from a loop's cut, from the leaf's cross-section
// (chain_cut_radii); from a fused leaf, with the fusion's other side walled off.
void band_chains(const Surface& S, DistanceFields& fields, const WindingNumber& w,
                 const Eigen::VectorXi& vertex_joint, Work& k, const FitOptions& opt,
                 const std::vector<FusedLeaf>& fused) {
  if (!(opt.chain_spacing > 0)) return;
  const int n = int(k.pos.size());
  const std::vector<int> nchild = child_counts(k);
  std::vector<double> radius;  // region radii, for chain_cut_radii
  if (opt.chain_cut_radii > 0 && fields.faces()) radius = region_radii(S, vertex_joint, k.pos);
  for (int leaf = 1; leaf < n; ++leaf) {
    if (nchild[leaf] != 0 || k.parent[leaf] < 0 || k.gone[leaf]) continue;
    std::vector<int> old;
    int top = k.parent[leaf], first = leaf;
    while (top > 0 && nchild[top] == 1) old.push_back(top), first = top, top = k.parent[top];
    // A fused leaf's bands would run on through its tip into the limb it is grown into:
    // measured from its nearest vertex this side of the fusion, with the other side walled off.
    const FusedLeaf* fusion = find_fused(fused, leaf);
    const int source = fusion ? S.nearest(k.pos[leaf], [&](int v) { return !fusion->walled[v]; })
                              : S.nearest(k.pos[leaf]);
    if (source < 0) continue;
    // At a loop's cut the leaf sits on the side of a tube, and the bands from one vertex
    // there wrap round the cut: the distance is measured from the cross-section through the
    // leaf (normal to its first bone) instead, with the loop's other side walled off.
    std::vector<std::pair<int, double>> seam;  // the section's vertices on the branch's side
    std::vector<char> wall;                    // those on the other side (or of the fusion)
    DistanceFields::Field cut;
    std::vector<std::pair<int, int>> edges;
    const Eigen::Vector3d u = (k.pos[old.empty() ? top : old.front()] - k.pos[leaf]).normalized();
    if (fusion) {
      wall = fusion->walled;
      cut.d = fields.compute(source, &cut.prev, &wall);
    } else if (!radius.empty() && at_loop_cut(S, vertex_joint, k, nchild, radius, leaf, opt) &&
               u.allFinite() && section_edges(S.V, *fields.faces(), k.pos[leaf], u, edges)) {
      wall.assign(S.V.rows(), 0);
      for (auto [a, b] : edges) wall[b] = 1;
      for (auto [a, b] : edges) seam.push_back({a, (S.V.row(a).transpose() - k.pos[leaf]).dot(u)});
      fields.compute(seam, cut.d, &cut.prev, &wall);
    }
    std::vector<char> is_source(S.V.rows(), 0);
    is_source[source] = seam.empty();
    for (auto [v, t] : seam) is_source[v] = 1;
    const DistanceFields::Field& field = seam.empty() && !fusion ? fields.from(source) : cut;
    int top_vertex = chain_top_vertex(S, field.d, k.pos[top], opt.chain_top_radii);
    // A path to the top through the mesh regions of the top's other subtrees (but those of
    // top's children: the surface around a junction belongs to any of its branches) is found
    // again outside them: from a leaf at the cut of a loop (knot1) the shorter way can run
    // through the loop's other half.
    DistanceFields::Field rerouted;
    bool through = false;
    if (std::isfinite(field.d[top_vertex])) {
      const std::vector<int> below = subtree_below(k, top);
      auto elsewhere = [&](int v) {
        const int j = vertex_joint[v];
        return !is_source[v] && j >= 0 && j < int(below.size()) && k.parent[j] != top &&
               below[j] >= 0 && below[j] != first;
      };
      for (int v = top_vertex; v >= 0 && !through; v = field.prev[v]) through = elsewhere(v);
      if (through) {
        std::vector<char> blocked(S.V.rows());
        for (int v = 0; v < S.V.rows(); ++v)
          blocked[v] = elsewhere(v) || (!wall.empty() && wall[v]);
        if (seam.empty())
          rerouted.d = fields.compute(source, &rerouted.prev, &blocked);
        else
          fields.compute(seam, rerouted.d, &rerouted.prev, &blocked);
        top_vertex = chain_top_vertex(S, rerouted.d, k.pos[top], opt.chain_top_radii);
      }
    }
    const std::vector<double>& d = through ? rerouted.d : field.d;
    const std::vector<int>& prev = through ? rerouted.prev : field.prev;
    double D = d[top_vertex];
    if (!std::isfinite(D)) continue;
    const double step = opt.chain_spacing * S.diag;
    bool anchor = false;
    if (opt.chain_top_anchor > 0) {
      // The distance (up to D) whose band centroid comes nearest the top joint.
      const std::vector<int> path = path_to_source(prev, top_vertex);
      std::vector<char> seen(S.V.rows(), 0);
      double nearest = std::numeric_limits<double>::infinity(), at = D;
      for (int i = 1; 0.25 * step * i <= D; ++i) {
        const double t = 0.25 * step * i;
        const Eigen::Vector3d c =
            band_centroid(S, d, nearest_on_path(path, d, t), t, 0.5 * step, seen);
        const double e = (c - k.pos[top]).norm();
        if (e < nearest) nearest = e, at = t;
      }
      D = at;
      anchor = nearest > opt.chain_top_anchor * step;
    }
    // At chain_spacing, 2 chain_spacing, ... from the leaf (the leaf's end moves little with
    // the sampling; the top, a junction, more), the last at least chain_top_gap spacings
    // short of the top. From a loop's cut, whose chain runs half the loop to the root (both
    // ends stay put), evenly: a fixed step drifts by up to half a spacing over that length.
    const int spaced = seam.empty() ? int(std::floor(D / step - opt.chain_top_gap))
                                    : int(std::lround(D / step)) - 1;
    const double gap = seam.empty() || spaced < 0 ? step : D / (spaced + 1);
    int m = std::max(0, spaced) + (anchor ? 1 : 0);
    if (opt.max_joints > 0)  // the replaced joints make room
      m = std::min(m, std::max(0, opt.max_joints - int(k.pos.size()) + int(old.size())));
    for (int o : old) k.gone[o] = 1;
    std::vector<double> ts;
    for (int i = 0; i < m; ++i) ts.push_back(anchor && i == m - 1 ? D : gap * (i + 1));
    const std::vector<Eigen::Vector3d> x =
        band_joints(S, w, d, prev, top_vertex, k.pos[top], k.pos[leaf], ts, 0.5 * step, true);
    int parent = top;
    const double min_bone = opt.min_bone * S.diag;
    for (int i = m - 1; i >= 0; --i) {  // from the top down; none by the joint above or the leaf
      if ((x[i] - k.pos[parent]).norm() < min_bone || (x[i] - k.pos[leaf]).norm() < min_bone)
        continue;
      parent = k.add(x[i], parent);
    }
    k.parent[leaf] = parent;
  }
}

}  // namespace meshrig::fit_detail
