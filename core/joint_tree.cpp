#include "core/joint_tree.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <string>
#include <vector>

#include "core/edge_graph.h"
#include "core/error.h"
#include "core/winding_number.h"

namespace meshrig {

NodeStats node_stats(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const CurveSkeleton& s) {
  const int n = int(s.nodes.rows());
  NodeStats st;
  st.area = Eigen::VectorXd::Zero(n);
  st.radius = Eigen::VectorXd::Zero(n);
  st.points.resize(n);
  Eigen::VectorXd va = Eigen::VectorXd::Zero(V.rows());
  for (int f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    double area = 0.5 * (b - a).cross(c - a).norm() / 3.0;
    for (int k = 0; k < 3; ++k) va[F(f, k)] += area;
  }
  for (int v = 0; v < V.rows(); ++v) {
    int a = s.vertex_node[v];
    st.area[a] += va[v];
    st.radius[a] += va[v] * (V.row(v) - s.nodes.row(a)).norm();
    st.points[a].push_back(V.row(v).transpose());
  }
  for (int a = 0; a < n; ++a) st.radius[a] = st.area[a] > 0 ? st.radius[a] / st.area[a] : 0.0;
  return st;
}

namespace {

// A rooted tree over curve-skeleton nodes, edited in place.
struct Tree {
  std::vector<int> parent;
  std::vector<std::vector<int>> children;
  std::vector<char> alive;
  std::vector<Eigen::Vector3d> pos;
  std::vector<double> radius, area;
  std::vector<int> owner;  // node -> node that now represents it
  const std::vector<std::vector<Eigen::Vector3d>>* points = nullptr;  // per node, its vertices
  int root = 0;

  int num_children(int i) const { return int(children[i].size()); }
  void remove_child(int p, int c) {
    auto& l = children[p];
    l.erase(std::remove(l.begin(), l.end(), c), l.end());
  }
  double len(int a, int b) const { return (pos[a] - pos[b]).norm(); }
  // Removes an end chain (leaf first, ending below top); top takes over its regions.
  void drop_chain(const std::vector<int>& chain, int top) {
    for (int i : chain) {
      alive[i] = 0;
      owner[i] = top;
      area[top] += area[i];
      children[i].clear();
    }
    remove_child(top, chain.back());
  }
};

bool is_key(const Tree& t, int i) { return i == t.root || t.num_children(i) != 1; }

// From leaf `leaf`, walks up to the first key node; returns it and the path length.
int chain_top(const Tree& t, int leaf, double& length, std::vector<int>* path) {
  length = 0;
  int i = leaf;
  if (path) path->clear();
  while (true) {
    if (path) path->push_back(i);
    int p = t.parent[i];
    length += t.len(i, p);
    i = p;
    if (is_key(t, i)) return i;
  }
}

// The farthest a path's mesh regions reach from point p.
double reach(const Tree& t, const std::vector<int>& path, const Eigen::Vector3d& p) {
  double r = 0;
  if (!t.points) return r;
  for (int i : path)
    for (const auto& q : (*t.points)[i]) r = std::max(r, (q - p).norm());
  return r;
}

// Whether the twig from top to leaf (its nodes in path) is a protrusion: along the
// direction top -> leaf its mesh region reaches beyond top's own region by at least
// `radii` times the twig's thickness (its nodes' area-weighted radius). A head above a
// broad shoulder node is short next to that node's radius, but sticks out of it.
bool protrudes(const Tree& t, int top, int leaf, const std::vector<int>& path, double radii) {
  if (!t.points || !(radii > 0)) return false;
  Eigen::Vector3d dir = t.pos[leaf] - t.pos[top];
  if (!(dir.norm() > 0)) return false;
  dir.normalize();
  double thick = 0, area = 0, top_ext = 0, twig_ext = 0;
  for (int i : path) thick += t.area[i] * t.radius[i], area += t.area[i];
  if (!(area > 0)) return false;
  thick /= area;
  for (const auto& q : (*t.points)[top]) top_ext = std::max(top_ext, (q - t.pos[top]).dot(dir));
  for (int i : path)
    for (const auto& q : (*t.points)[i]) twig_ext = std::max(twig_ext, (q - t.pos[top]).dot(dir));
  return thick > 0 && twig_ext - top_ext >= radii * thick;
}

void prune_twigs(Tree& t, double prune_radii, double reach_radii, double protrude_radii,
                 double keep_length) {
  while (true) {
    int best_leaf = -1, best_top = -1;
    double best_ratio = std::numeric_limits<double>::infinity();
    std::vector<int> leaves;
    for (int i = 0; i < int(t.parent.size()); ++i)
      if (t.alive[i] && i != t.root && t.num_children(i) == 0) leaves.push_back(i);
    if (leaves.size() <= 2) return;  // a single chain: nothing is a twig
    for (int leaf : leaves) {
      double length;
      int top = chain_top(t, leaf, length, nullptr);
      // Only twigs that hang off a branch point (or the root with other children).
      if (t.num_children(top) < 2 && top != t.root) continue;
      if (top == t.root && t.num_children(top) < 2) continue;
      double ratio = length / std::max(t.radius[top], 1e-300);
      if (ratio >= prune_radii || ratio >= best_ratio || length >= keep_length) continue;
      std::vector<int> path;
      chain_top(t, leaf, length, &path);
      const double reached = reach(t, path, t.pos[top]);
      if (reached / std::max(t.radius[top], 1e-300) >= reach_radii) continue;
      if (reached >= keep_length) continue;  // a limb that contraction retracted
      if (protrudes(t, top, leaf, path, protrude_radii)) continue;
      best_ratio = ratio; best_leaf = leaf; best_top = top;
    }
    if (best_leaf < 0) return;
    std::vector<int> path;
    double length;
    chain_top(t, best_leaf, length, &path);
    t.drop_chain(path, best_top);
  }
}

// Merges branch points joined by a short path (the lower one into the upper one), the one
// farthest from the root along the tree first: the result does not depend on how the nodes
// are numbered (merging a middle branch point into the root first can leave a lower one out
// of reach).
void merge_branch_points(Tree& t, double merge_radii) {
  const int n = int(t.parent.size());
  bool changed = true;
  while (changed) {
    changed = false;
    std::vector<double> depth(n, 0.0);
    for (int b = 0; b < n; ++b)
      for (int x = b; t.alive[x] && t.parent[x] >= 0; x = t.parent[x])
        depth[b] += t.len(x, t.parent[x]);
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth[a] > depth[b]; });
    for (int b : order) {
      if (changed) break;
      if (!t.alive[b] || b == t.root || t.num_children(b) < 2) continue;
      // Walk up from b to the next key node.
      std::vector<int> path;
      double length = 0;
      int i = b;
      while (true) {
        int p = t.parent[i];
        length += t.len(i, p);
        i = p;
        if (is_key(t, i)) break;
        path.push_back(i);
      }
      int top = i;
      if (t.num_children(top) < 2 && top != t.root) continue;
      double r = std::max(t.radius[top], t.radius[b]);
      if (length >= merge_radii * r) continue;
      // Remove the path nodes and b; b's children hang from top.
      int first = path.empty() ? b : path.back();  // child of top on the way to b
      t.remove_child(top, first);
      for (int c : t.children[b]) {
        t.parent[c] = top;
        t.children[top].push_back(c);
      }
      std::sort(t.children[top].begin(), t.children[top].end());
      double wa = t.area[top], wb = t.area[b];
      if (top != t.root && wa + wb > 0) t.pos[top] = (wa * t.pos[top] + wb * t.pos[b]) / (wa + wb);
      path.push_back(b);
      for (int k : path) {
        t.alive[k] = 0;
        t.owner[k] = top;
        t.area[top] += t.area[k];
        t.children[k].clear();
      }
      changed = true;
    }
  }
}

// Douglas-Peucker over a polyline: marks kept points.
bool segment_inside(const WindingNumber* inside, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (!inside) return true;
  for (int k = 1; k < 10; ++k)
    if (std::abs((*inside)(Eigen::Vector3d(a + (b - a) * (k / 10.0)))) <= 0.5) return false;
  return true;
}

void douglas_peucker(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& tol, int a,
                     int b, std::vector<char>& keep, const WindingNumber* inside) {
  if (b - a < 2) return;
  Eigen::Vector3d d = p[b] - p[a];
  double dl = d.squaredNorm();
  int best = -1;
  double best_excess = 0;
  for (int i = a + 1; i < b; ++i) {
    Eigen::Vector3d w = p[i] - p[a];
    double s = dl > 0 ? std::clamp(w.dot(d) / dl, 0.0, 1.0) : 0.0;
    double dist = (w - s * d).norm();
    double excess = dist / tol[i];
    if (excess > 1.0 && excess > best_excess) { best_excess = excess; best = i; }
  }
  if (best < 0) {
    if (segment_inside(inside, p[a], p[b])) return;
    // The bone leaves the mesh: split at the farthest node anyway.
    double far = -1;
    for (int i = a + 1; i < b; ++i) {
      Eigen::Vector3d w = p[i] - p[a];
      double s = dl > 0 ? std::clamp(w.dot(d) / dl, 0.0, 1.0) : 0.0;
      double dist = (w - s * d).norm();
      if (dist > far) { far = dist; best = i; }
    }
  }
  keep[best] = 1;
  douglas_peucker(p, tol, a, best, keep, inside);
  douglas_peucker(p, tol, best, b, keep, inside);
}

// The share of the curve's length on its cycles (what is left after ends are trimmed away
// repeatedly): 1 for a ring, 0 for a tree.
double loop_fraction(const EdgeGraph& adj) {
  const int n = int(adj.size());
  std::vector<int> degree(n);
  std::vector<char> trimmed(n, 0);
  std::vector<int> ends;
  for (int i = 0; i < n; ++i) {
    degree[i] = int(adj[i].size());
    if (degree[i] <= 1) ends.push_back(i);
  }
  while (!ends.empty()) {
    int u = ends.back();
    ends.pop_back();
    if (trimmed[u]) continue;
    trimmed[u] = 1;
    for (auto [v, l] : adj[u])
      if (!trimmed[v] && --degree[v] <= 1) ends.push_back(v);
  }
  double all = 0, loops = 0;  // each edge is seen from both ends
  for (int u = 0; u < n; ++u)
    for (auto [v, l] : adj[u]) {
      all += l;
      if (!trimmed[u] && !trimmed[v]) loops += l;
    }
  return all > 0 ? loops / all : 0.0;
}

// The root of a curve that is mostly loop (JointTreeOptions::root_smoothing): of the peaks
// of the area-weighted mean radius over a Gaussian window along the curve (no higher node
// within the window's width) within root_tie of the highest, the one nearest the bounding
// box's centre (the origin of the curve's coordinates).
int loop_root(const CurveSkeleton& s, const NodeStats& stats, const EdgeGraph& adj,
              const JointTreeOptions& opt) {
  const int n = int(adj.size());
  const double sig = opt.root_smoothing;
  std::vector<double> score(n, 0.0);
  std::vector<std::vector<int>> window(n);  // the nodes within sig along the curve
  for (int i = 0; i < n; ++i) {
    const std::vector<double> d = shortest_paths(adj, i);
    double w = 0, sr = 0;
    for (int j = 0; j < n; ++j) {
      if (!(d[j] < 4 * sig)) continue;
      if (d[j] <= sig) window[i].push_back(j);
      double g = std::exp(-0.5 * (d[j] / sig) * (d[j] / sig)) * stats.area[j];
      w += g;
      sr += g * stats.radius[j];
    }
    score[i] = w > 0 ? sr / w : 0.0;
  }
  auto higher = [&](int a, int b) {
    return score[a] > score[b] || (score[a] == score[b] && a < b);
  };
  const double best = *std::max_element(score.begin(), score.end());
  double nearest = std::numeric_limits<double>::infinity();
  int root = 0;
  for (int i = 0; i < n; ++i) {
    if (score[i] < (1 - opt.root_tie) * best) continue;
    bool peak = true;
    for (int j : window[i]) peak = peak && !higher(j, i);
    double c = s.nodes.row(i).norm();
    if (peak && c < nearest) {
      nearest = c;
      root = i;
    }
  }
  return root;
}

struct OutJoint {
  Eigen::Vector3d pos;
  int parent;
  int node;  // the curve node it stands for, or -1 for an inserted point
};

// The cycle that the edge (a, b) closes in the shortest-path tree `parent`: from a up to
// their lowest common ancestor (*lca), then down to b; empty when they have none.
std::vector<int> tree_cycle(const std::vector<int>& parent, int a, int b, int* lca) {
  std::vector<char> on(parent.size(), 0);
  for (int x = a; x >= 0; x = parent[x]) on[x] = 1;
  std::vector<int> down;
  int l = b;
  while (l >= 0 && !on[l]) down.push_back(l), l = parent[l];
  if (l < 0) return {};
  std::vector<int> cycle;
  for (int x = a; x != l; x = parent[x]) cycle.push_back(x);
  cycle.push_back(l);
  cycle.insert(cycle.end(), down.rbegin(), down.rend());
  *lca = l;
  return cycle;
}

// A fused appendage's cut (JointTreeOptions::fusion_radii): the edge from the arc's end node
// to the far junction, and the nodes walled off for the arc's chain.
struct Fusion {
  int end, far;
  std::vector<int> walled;
};

// The fused appendages' cuts, on the shortest-path tree from the root; each cut edge is
// removed from adj.
std::vector<Fusion> fusion_cuts(EdgeGraph& adj, const Eigen::VectorXd& radius, int root,
                                const JointTreeOptions& opt) {
  std::vector<Fusion> cuts;
  if (!(opt.fusion_radii > 0)) return cuts;
  const int n = int(adj.size());
  std::vector<int> parent;
  const std::vector<double> dist = shortest_paths(adj, root, &parent);
  for (int a = 0; a < n; ++a)
    for (auto [b, len] : adj[a]) {
      if (b < a || parent[a] == b || parent[b] == a) continue;
      if (!std::isfinite(dist[a]) || !std::isfinite(dist[b])) continue;
      int l = -1;
      const std::vector<int> cyc = tree_cycle(parent, a, b, &l);
      if (cyc.empty()) continue;
      const double r = std::max(radius[a], radius[b]);
      if (!(dist[a] + dist[b] + len - 2 * dist[l] < opt.fusion_radii * r)) continue;
      // The arcs between the cycle's junctions (nodes of degree > 2): the thinnest, if thin.
      const int m = int(cyc.size());
      std::vector<int> junction;
      for (int i = 0; i < m; ++i)
        if (adj[cyc[i]].size() > 2) junction.push_back(i);
      if (junction.size() < 2) continue;
      double total = 0;
      for (int x : cyc) total += radius[x];
      int best = -1;
      double best_ratio = opt.fusion_thin;
      for (size_t k = 0; k < junction.size(); ++k) {
        const int i0 = junction[k], i1 = junction[(k + 1) % junction.size()];
        double sum = 0;
        int count = 0;
        for (int i = (i0 + 1) % m; i != i1; i = (i + 1) % m) sum += radius[cyc[i]], ++count;
        if (count == 0 || count == m - 2) continue;  // nothing but junctions to compare with
        const double ratio = (sum / count) / ((total - sum) / (m - count));
        if (ratio < best_ratio) best_ratio = ratio, best = int(k);
      }
      if (best < 0) continue;
      const int i0 = junction[best], i1 = junction[(best + 1) % junction.size()];
      const bool far_is_1 = dist[cyc[i1]] >= dist[cyc[i0]];
      const int far = cyc[far_is_1 ? i1 : i0], near = cyc[far_is_1 ? i0 : i1];
      std::vector<char> arc(n, 0), walled(n, 0);
      for (int i = (i0 + 1) % m; i != i1; i = (i + 1) % m) arc[cyc[i]] = 1;
      for (int x : cyc) walled[x] = !arc[x] && x != near;
      for (auto [y, w] : adj[far]) walled[y] = walled[y] || (!arc[y] && y != near);
      Fusion f{cyc[far_is_1 ? (i1 + m - 1) % m : (i0 + 1) % m], far, {}};
      for (int x = 0; x < n; ++x)
        if (walled[x]) f.walled.push_back(x);
      cuts.push_back(f);
    }
  auto unlink = [&](int x, int y) {
    auto& e = adj[x];
    e.erase(std::remove_if(e.begin(), e.end(), [y](const auto& p) { return p.first == y; }),
            e.end());
  };
  for (const Fusion& f : cuts) unlink(f.end, f.far), unlink(f.far, f.end);
  return cuts;
}

}  // namespace

Skeleton build_joint_tree(const CurveSkeleton& s, const NodeStats& stats,
                          const JointTreeOptions& opt, Eigen::VectorXi* node_joint,
                          std::vector<FusedEnd>* fused) {
  const int n = int(s.nodes.rows());
  if (n == 0) throw Error(ErrorCode::internal, "joint tree: empty curve skeleton");
  EdgeGraph adj(n);
  for (auto [a, b] : s.edges) {
    double l = (s.nodes.row(a) - s.nodes.row(b)).norm();
    adj[a].push_back({b, l});
    adj[b].push_back({a, l});
  }
  int root = 0;
  if (opt.root_smoothing > 0 && loop_fraction(adj) >= opt.loop_fraction) {
    root = loop_root(s, stats, adj, opt);
  } else {
    // Root: the node of largest region volume (area x radius).
    for (int i = 1; i < n; ++i)
      if (stats.area[i] * stats.radius[i] > stats.area[root] * stats.radius[root]) root = i;
  }
  const std::vector<Fusion> fusions = fusion_cuts(adj, stats.radius, root, opt);
  // Shortest-path tree from the root: cuts every cycle.
  Tree t;
  t.parent.assign(n, -1);
  t.children.resize(n);
  t.alive.assign(n, 0);
  t.pos.resize(n);
  t.radius.resize(n);
  t.area.resize(n);
  t.owner.resize(n);
  for (int i = 0; i < n; ++i) {
    t.pos[i] = s.nodes.row(i).transpose();
    t.radius[i] = stats.radius[i];
    t.area[i] = stats.area[i];
    t.owner[i] = i;
  }
  t.root = root;
  {
    const std::vector<double> dist = shortest_paths(adj, root, &t.parent);
    for (int i = 0; i < n; ++i) t.alive[i] = std::isfinite(dist[i]);
    for (int i = 0; i < n; ++i) {
      if (!t.alive[i]) t.owner[i] = root;  // unreachable (should not happen on one component)
      if (t.alive[i] && t.parent[i] >= 0) t.children[t.parent[i]].push_back(i);
    }
    // Each edge left out of the tree closed a cycle (the fused appendages' cuts are no
    // longer in adj). A cycle shorter than cycle_radii local radii is a loop that surgery
    // left inside a limb, not a handle: cutting it leaves two parallel chains ending at the
    // cut, so the shorter one is dropped. Edges in the order of s.edges (sorted).
    for (int a = 0; a < n; ++a)
      for (auto [b, len] : adj[a]) {
        if (b < a) continue;
        if (!t.alive[a] || !t.alive[b] || t.parent[a] == b || t.parent[b] == a) continue;
        int l = -1;
        if (tree_cycle(t.parent, a, b, &l).empty()) continue;
        const double cycle = dist[a] + dist[b] + len - 2 * dist[l];
        double r = std::max(t.radius[a], t.radius[b]);
        if (!(cycle < opt.cycle_radii * r)) continue;
        double inf = std::numeric_limits<double>::infinity(), lu = inf, lv = inf;
        std::vector<int> pu, pv;
        int tu = -1, tv = -1;
        if (t.num_children(a) == 0) tu = chain_top(t, a, lu, &pu);
        if (t.num_children(b) == 0) tv = chain_top(t, b, lv, &pv);
        if (tu < 0 && tv < 0) continue;
        const std::vector<int>& drop = lu <= lv ? pu : pv;
        int top = lu <= lv ? tu : tv;
        t.drop_chain(drop, top);
      }
  }
  t.points = &stats.points;
  prune_twigs(t, opt.prune_radii, opt.prune_reach_radii, opt.prune_protrude_radii,
              opt.prune_keep_length);
  merge_branch_points(t, opt.merge_radii);
  prune_twigs(t, opt.prune_radii, opt.prune_reach_radii, opt.prune_protrude_radii,
              opt.prune_keep_length);

  // Chains between key nodes become bones: keep bends, split long stretches.
  const double detail = std::clamp(opt.detail, 0.0, 1.0);
  const double seg_radii =
      opt.max_segment_radii_coarse + (opt.max_segment_radii_fine - opt.max_segment_radii_coarse) * detail;
  std::vector<OutJoint> joints;
  std::vector<int> node_to_joint(n, -1);
  joints.push_back({t.pos[root], -1, root});
  node_to_joint[root] = 0;
  // Children of a key node, largest subtree first (then by index) for stable naming.
  std::vector<double> subtree(n, 0.0);
  {
    std::vector<int> order;
    std::vector<int> stack = {root};
    while (!stack.empty()) {
      int u = stack.back();
      stack.pop_back();
      order.push_back(u);
      for (int c : t.children[u]) stack.push_back(c);
    }
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      int u = *it;
      for (int c : t.children[u]) subtree[u] += subtree[c] + t.len(u, c);
    }
  }
  std::vector<std::vector<int>> chain_joints;  // per branch: its joint indices in order
  std::queue<int> keys;
  keys.push(root);
  while (!keys.empty()) {
    int k = keys.front();
    keys.pop();
    std::vector<int> kids = t.children[k];
    std::stable_sort(kids.begin(), kids.end(), [&](int a, int b) {
      double sa = subtree[a] + t.len(k, a), sb = subtree[b] + t.len(k, b);
      return sa > sb;
    });
    for (int c : kids) {
      std::vector<int> path = {k};
      int i = c;
      while (true) {
        path.push_back(i);
        if (is_key(t, i)) break;
        i = t.children[i][0];
      }
      int m = int(path.size());
      std::vector<Eigen::Vector3d> p(m);
      std::vector<double> tol(m);
      std::vector<double> arc(m, 0.0);
      double mean_r = 0;
      for (int j = 0; j < m; ++j) {
        p[j] = t.pos[path[j]];
        tol[j] = std::max(opt.bend_radii * t.radius[path[j]], 1e-12);
        mean_r += t.radius[path[j]] / m;
        if (j > 0) arc[j] = arc[j - 1] + (p[j] - p[j - 1]).norm();
      }
      std::vector<char> keep(m, 0);
      keep[0] = keep[m - 1] = 1;
      douglas_peucker(p, tol, 0, m - 1, keep, opt.inside);
      const double max_seg = std::max(seg_radii * mean_r, 1e-12);
      std::vector<int> this_chain;
      int prev_joint = node_to_joint[k];
      int last_kept = 0;
      for (int j = 1; j < m; ++j) {
        if (!keep[j]) continue;
        // Split the stretch last_kept..j into equal arc-length pieces if it is long.
        double stretch = arc[j] - arc[last_kept];
        int pieces = int(std::ceil(stretch / max_seg - 1e-9));
        // The split points are the chain's own nodes nearest (in arc length) to equal
        // spacing; where the chain has no node there, the point on the polyline.
        int used = last_kept;
        for (int q = 1; q < pieces; ++q) {
          double target = arc[last_kept] + stretch * q / pieces;
          int s2 = last_kept;
          while (s2 + 1 < j && arc[s2 + 1] < target) ++s2;
          int near = (s2 + 1 < j && arc[s2 + 1] - target < target - arc[s2]) ? s2 + 1 : s2;
          Eigen::Vector3d x;
          int node = -1;
          if (near > used && near < j && std::abs(arc[near] - target) < 0.25 * stretch / pieces) {
            x = p[near];
            node = path[near];
            used = near;
          } else {
            double seg = arc[s2 + 1] - arc[s2];
            double w = seg > 0 ? (target - arc[s2]) / seg : 0.0;
            x = (1 - w) * p[s2] + w * p[s2 + 1];
          }
          joints.push_back({x, prev_joint, node});
          prev_joint = int(joints.size()) - 1;
          if (node >= 0) node_to_joint[node] = prev_joint;
          this_chain.push_back(prev_joint);
        }
        joints.push_back({p[j], prev_joint, path[j]});
        prev_joint = int(joints.size()) - 1;
        node_to_joint[path[j]] = prev_joint;
        this_chain.push_back(prev_joint);
        last_kept = j;
      }
      chain_joints.push_back(this_chain);
      keys.push(path.back());
    }
  }

  // max_joints: drop the interior joint that deviates least from its bone, else the
  // shortest end bone, until the cap holds.
  std::vector<char> jalive(joints.size(), 1);
  std::vector<int> jalias(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) jalias[j] = int(j);
  if (opt.max_joints > 0) {
    int count = int(joints.size());
    while (count > std::max(opt.max_joints, 1)) {
      std::vector<int> nchild(joints.size(), 0), only_child(joints.size(), -1);
      for (size_t j = 1; j < joints.size(); ++j)
        if (jalive[j]) { ++nchild[joints[j].parent]; only_child[joints[j].parent] = int(j); }
      int best = -1;
      double best_cost = std::numeric_limits<double>::infinity();
      for (size_t j = 1; j < joints.size(); ++j) {
        if (!jalive[j] || nchild[j] != 1) continue;
        Eigen::Vector3d a = joints[joints[j].parent].pos, b = joints[only_child[j]].pos;
        Eigen::Vector3d d = b - a, w = joints[j].pos - a;
        double dl = d.squaredNorm();
        double sp = dl > 0 ? std::clamp(w.dot(d) / dl, 0.0, 1.0) : 0.0;
        double cost = (w - sp * d).norm();
        if (cost < best_cost) { best_cost = cost; best = int(j); }
      }
      if (best < 0) {  // only branch points and ends left: drop the shortest end bone
        for (size_t j = 1; j < joints.size(); ++j) {
          if (!jalive[j] || nchild[j] != 0) continue;
          double cost = (joints[j].pos - joints[joints[j].parent].pos).norm();
          if (cost < best_cost) { best_cost = cost; best = int(j); }
        }
        if (best < 0) break;
      } else {
        joints[only_child[best]].parent = joints[best].parent;
      }
      jalive[best] = 0;
      jalias[best] = joints[best].parent;
      --count;
    }
  }
  auto resolve = [&](int j) {
    while (!jalive[j]) j = jalias[j];
    return j;
  };

  // Output in the order built (parents first), renumbered, with names.
  std::vector<int> out_index(joints.size(), -1);
  Skeleton sk;
  for (size_t j = 0; j < joints.size(); ++j) {
    if (!jalive[j]) continue;
    out_index[j] = int(sk.joints.size());
    Joint J;
    J.parent = joints[j].parent < 0 ? -1 : out_index[resolve(joints[j].parent)];
    J.position = joints[j].pos;
    sk.joints.push_back(J);
  }
  sk.joints[0].name = "root";
  std::vector<int> nchild(sk.joints.size(), 0);
  for (const auto& J : sk.joints)
    if (J.parent >= 0) ++nchild[J.parent];
  int b = 0;
  for (const auto& chain : chain_joints) {
    int k = 0;
    bool any = false;
    for (int j : chain) any |= bool(jalive[j]);
    if (!any) continue;
    ++b;
    for (int j : chain) {
      if (!jalive[j]) continue;
      Joint& J = sk.joints[out_index[j]];
      ++k;
      J.name = "limb_" + std::to_string(b) + "_" + std::to_string(k);
      if (nchild[out_index[j]] == 0) J.name = "limb_" + std::to_string(b) + "_end";
    }
  }
  Eigen::VectorXi own_node_joint;
  if (!node_joint && fused) node_joint = &own_node_joint;
  if (node_joint) {
    node_joint->resize(n);
    for (int i = 0; i < n; ++i) {
      int o = i;
      while (t.owner[o] != o) o = t.owner[o];
      int j = node_to_joint[o];
      if (j < 0) {
        // An interior node not kept as a joint: the nearest joint of the output.
        double best = std::numeric_limits<double>::infinity();
        for (size_t q = 0; q < joints.size(); ++q) {
          if (!jalive[q]) continue;
          double d = (joints[q].pos - s.nodes.row(i).transpose()).squaredNorm();
          if (d < best) { best = d; j = int(q); }
        }
      }
      (*node_joint)[i] = out_index[resolve(j)];
    }
  }
  if (fused) {
    fused->clear();
    std::vector<int> children(sk.joints.size(), 0);
    for (const Joint& J : sk.joints)
      if (J.parent >= 0) ++children[J.parent];
    for (const Fusion& f : fusions) {
      const int j = (*node_joint)[f.end];
      if (j > 0 && children[j] == 0) fused->push_back({j, f.walled});
    }
  }
  return sk;
}

}  // namespace meshrig

