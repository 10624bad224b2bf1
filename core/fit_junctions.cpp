#include "core/fit_detail.h"

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include "core/cross_section.h"
#include "core/union_find.h"

namespace meshrig::fit_detail {

namespace {

// Per joint: its bones' other ends (children, then the parent), without gone joints.
std::vector<std::vector<int>> bone_neighbours(const Work& k) {
  std::vector<std::vector<int>> nb(k.pos.size());
  for (size_t j = 0; j < k.pos.size(); ++j)
    if (k.parent[j] >= 0 && !k.gone[j]) nb[k.parent[j]].push_back(int(j));
  for (size_t j = 0; j < k.pos.size(); ++j)
    if (k.parent[j] >= 0 && !k.gone[j]) nb[j].push_back(k.parent[j]);
  return nb;
}

// The leaves reached from `from` through its neighbour `first`, each with its length along
// the bones, nearest first (in the order of the walk among equal lengths).
std::vector<std::pair<double, int>> leaves_by_length(const Work& k,
                                                     const std::vector<std::vector<int>>& nb,
                                                     int from, int first) {
  struct Step {
    int joint, back;
    double length;
  };
  std::vector<Step> queue = {{first, from, (k.pos[first] - k.pos[from]).norm()}};
  std::vector<std::pair<double, int>> found;
  for (size_t q = 0; q < queue.size(); ++q) {
    const Step s = queue[q];
    if (nb[s.joint].size() == 1) {
      found.push_back({s.length, s.joint});
      continue;
    }
    for (int x : nb[s.joint])
      if (x != s.back) queue.push_back({x, s.joint, s.length + (k.pos[x] - k.pos[s.joint]).norm()});
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  return found;
}

// The leaves reached from `from` through its neighbour `first` that count for its saddle
// band: the nearest along the bones, then the others within (1 + tie) times its length
// (tie > 0) or within (1 + straight_tie) times the least straight distance from `from`
// (straight_tie > 0), nearest along the bones first; empty when there is none.
std::vector<int> near_leaves(const Work& k, const std::vector<std::vector<int>>& nb, int from,
                             int first, double tie, double straight_tie) {
  std::vector<int> out;
  const std::vector<std::pair<double, int>> found = leaves_by_length(k, nb, from, first);
  auto straight = [&](int leaf) { return (k.pos[leaf] - k.pos[from]).norm(); };
  double least = std::numeric_limits<double>::infinity();
  for (const auto& f : found) least = std::min(least, straight(f.second));
  for (size_t i = 0; i < found.size(); ++i)
    if (i == 0 || (tie > 0 && found[i].first <= (1 + tie) * found.front().first) ||
        (straight_tie > 0 && straight(found[i].second) <= (1 + straight_tie) * least))
      out.push_back(found[i].second);
  return out;
}

// The vertex where the front of d (growing from its source) first separates the given
// vertices: sweeping from the farthest vertex down (`order`), the one at which they all
// join (-1: never).
int saddle_vertex(const Surface& S, const std::vector<double>& d, const std::vector<int>& order,
                  const std::vector<int>& ends) {
  const int nv = int(S.V.rows());
  UnionFind sets(nv);
  std::vector<char> in(nv, 0);
  for (int v : order) {
    if (!std::isfinite(d[v])) continue;
    in[v] = 1;
    for (int u : S.nb[v])
      if (in[u]) sets.unite(u, v);
    bool joined = true;
    for (int e : ends) joined = joined && in[e] && sets.find(e) == sets.find(ends.front());
    if (joined) return v;
  }
  return -1;
}

// The area centroid of the patch of surface within every (d, t) pair's distance t, grown
// from the vertex that qualifies nearest p; its area in `area` (0: no vertex qualifies).
Eigen::Vector3d patch_centroid(
    const Surface& S, const std::vector<std::pair<const std::vector<double>*, double>>& within,
    const Eigen::Vector3d& p, std::vector<char>& seen, double& area) {
  auto in = [&](int v) {
    for (const auto& [d, t] : within)
      if (!((*d)[v] <= t)) return false;
    return true;
  };
  area = 0;
  int start = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int v = 0; v < int(S.V.rows()); ++v)
    if (in(v) && (S.V.row(v).transpose() - p).squaredNorm() < best)
      best = (S.V.row(v).transpose() - p).squaredNorm(), start = v;
  if (start < 0) return p;
  std::vector<int> patch = {start};
  seen[start] = 1;
  for (size_t q = 0; q < patch.size(); ++q)
    for (int u : S.nb[patch[q]])
      if (!seen[u] && in(u)) seen[u] = 1, patch.push_back(u);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : patch) c += S.va[v] * S.V.row(v).transpose(), area += S.va[v], seen[v] = 0;
  return area > 0 ? Eigen::Vector3d(c / area) : p;
}

}  // namespace

// junction_merge_radii: a junction (a joint with two or more children) whose inner branch
// up to the next junction is shorter than that many times the larger of the two joints'
// region radii merges into the upper one, which moves to their mean position: one 4-way
// joint and two 3-way joints a little apart (chosen by how surgery sampled the surface) are
// the same junction. The merged joints are flagged gone.
void merge_junctions(const Surface& S, const Eigen::VectorXi& vertex_joint, Work& k,
                     const FitOptions& opt) {
  if (!(opt.junction_merge_radii > 0)) return;
  const int n = int(k.pos.size());
  const std::vector<double> radius = region_radii(S, vertex_joint, k.pos);
  std::vector<double> weight(n, 1.0);
  bool changed = true;
  while (changed) {
    changed = false;
    const std::vector<int> nchild = child_counts(k);
    for (int b = 1; b < n && !changed; ++b) {
      if (k.gone[b] || k.parent[b] < 0 || nchild[b] < 2) continue;
      std::vector<int> between;
      int a = k.parent[b];
      double length = (k.pos[b] - k.pos[a]).norm();
      while (k.parent[a] >= 0 && nchild[a] == 1) {
        between.push_back(a);
        length += (k.pos[a] - k.pos[k.parent[a]]).norm();
        a = k.parent[a];
      }
      if (nchild[a] < 2 || !(length < opt.junction_merge_radii * std::max(radius[a], radius[b])))
        continue;
      for (int j = 0; j < n; ++j)
        if (k.parent[j] == b && !k.gone[j]) k.parent[j] = a;
      k.pos[a] = (weight[a] * k.pos[a] + weight[b] * k.pos[b]) / (weight[a] + weight[b]);
      weight[a] += weight[b];
      k.gone[b] = 1;
      for (int j : between) k.gone[j] = 1;
      changed = true;
    }
  }
}

// junction_saddle_width: each junction moves to the mean of its branches' saddle bands, or
// (junction_patch_area) a blob's junction to its patch's centroid (FitOptions), when that is
// inside the mesh.
void junction_saddles(const Surface& S, DistanceFields& fields, const WindingNumber& w, Work& k,
                      const FitOptions& opt) {
  if (!(opt.junction_saddle_width > 0)) return;
  const int n = int(k.pos.size());
  const std::vector<std::vector<int>> nb = bone_neighbours(k);
  std::vector<char> seen(S.V.rows(), 0);
  std::vector<std::pair<int, Eigen::Vector3d>> moves;
  for (int J = 0; J < n; ++J) {
    if (k.gone[J] || nb[J].size() < 3) continue;
    std::vector<std::vector<int>> near;  // per branch: its nearest leaf first
    for (int first : nb[J])
      near.push_back(
          near_leaves(k, nb, J, first, opt.junction_leaf_tie, opt.junction_straight_tie));
    if (std::any_of(near.begin(), near.end(), [](const auto& l) { return l.empty(); })) continue;
    std::vector<int> leaf;
    for (const auto& l : near) leaf.push_back(l.front());
    std::vector<int> source;  // each leaf's nearest surface vertex
    for (int l : leaf) source.push_back(S.nearest(k.pos[l]));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    size_t found = 0;
    std::vector<std::pair<const std::vector<double>*, double>> within;  // per nearest leaf
    for (size_t i = 0; i < leaf.size(); ++i) {
      std::vector<int> ends;
      for (size_t o = 0; o < leaf.size(); ++o)
        if (o != i) ends.push_back(source[o]);
      // The band at the saddle from the nearest leaf, and (junction_leaf_tie) the mean with
      // the branch's other leaves about as near; without the nearest's, no move.
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      double count = 0;
      for (int l : near[i]) {  // the nearest (leaf[i]) first
        const int from = l == leaf[i] ? source[i] : S.nearest(k.pos[l]);
        const std::vector<double>& d = fields.from(from).d;
        const int saddle = saddle_vertex(S, d, fields.farthest_first(from), ends);
        if (saddle < 0 && l == leaf[i]) break;
        if (saddle < 0) continue;
        if (l == leaf[i]) within.push_back({&d, d[saddle]});
        c += band_centroid(S, d, saddle, d[saddle], opt.junction_saddle_width * S.diag, seen);
        ++count;
      }
      if (!(count > 0)) break;
      sum += c / count;
      ++found;
    }
    if (found < leaf.size()) continue;
    Eigen::Vector3d p = sum / double(found);
    if (opt.junction_patch_area > 0) {  // a blob's junction: its patch's centroid
      double area = 0;
      const Eigen::Vector3d c = patch_centroid(S, within, p, seen, area);
      if (area >= opt.junction_patch_area * S.diag * S.diag) p = c;
    }
    if (deep_inside(w, p, S.margin())) moves.push_back({J, p});
  }
  for (const auto& [j, p] : moves) k.pos[j] = p;
}

// inner_resample: an inner branch's interior joints replaced by joints along its bones at
// multiples of chain_spacing from its upper junction, the last at least inner_end_gap
// spacings short of the lower one; with inner_section_reach, each at its cross-section's
// centroid.
void resample_inner(const Surface& S, const Eigen::MatrixXi& F, const WindingNumber& w, Work& k,
                    const FitOptions& opt) {
  if (!opt.inner_resample || !(opt.chain_spacing > 0)) return;
  const int n = int(k.pos.size());
  const std::vector<int> nchild = child_counts(k);
  const double step = opt.chain_spacing * S.diag;
  for (int b = 0; b < n; ++b) {
    if (k.gone[b] || k.parent[b] < 0 || nchild[b] < 2) continue;
    std::vector<Eigen::Vector3d> line = {k.pos[b]};  // b up to the junction a
    std::vector<int> old;
    int a = k.parent[b];
    while (k.parent[a] >= 0 && nchild[a] == 1)
      old.push_back(a), line.push_back(k.pos[a]), a = k.parent[a];
    line.push_back(k.pos[a]);                // a: a junction, or the root
    std::reverse(line.begin(), line.end());  // a down to b
    std::vector<double> at = {0.0};          // length along the line at each point
    for (size_t i = 1; i < line.size(); ++i)
      at.push_back(at.back() + (line[i] - line[i - 1]).norm());
    const double length = at.back();
    int m = std::max(0, int(std::floor(length / step - opt.inner_end_gap)));
    if (opt.max_joints > 0)  // the replaced joints make room
      m = std::min(m, std::max(0, opt.max_joints - int(k.pos.size()) + int(old.size())));
    for (int o : old) k.gone[o] = 1;
    auto along = [&](double s) {  // the point at length s along the line
      s = std::clamp(s, 0.0, length);
      size_t seg = 1;
      while (seg + 1 < line.size() && at[seg] < s) ++seg;
      const double l = at[seg] - at[seg - 1];
      const double f = l > 0 ? (s - at[seg - 1]) / l : 0.0;
      return Eigen::Vector3d(line[seg - 1] + f * (line[seg] - line[seg - 1]));
    };
    int parent = a;
    for (int i = 1; i <= m; ++i) {
      Eigen::Vector3d q = along(step * i), c;
      const Eigen::Vector3d u = along(step * (i + 1)) - along(step * (i - 1));
      if (opt.inner_section_reach > 0 && u.norm() > 0 &&
          section_centroid(S.V, F, q, u.normalized(), c) &&
          (c - q).norm() <= opt.inner_section_reach * S.diag && deep_inside(w, c, S.margin()))
        q = c;
      parent = k.add(q, parent);
    }
    k.parent[b] = parent;
  }
}

}  // namespace meshrig::fit_detail
