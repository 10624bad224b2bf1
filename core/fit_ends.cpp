#include "core/fit_detail.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/closest_point.h"
#include "core/geodesic_tips.h"

namespace meshrig::fit_detail {

namespace {

// The fine tips no tip of S stands for, appended to `tips` at their nearest vertex of S.
// Each of S's tips (most persistent first) claims its nearest fine tip: one persistent end
// may peak at another vertex on each surface (a bust's crown or a horn). An unclaimed one
// of finite persistence farther than `apart` (diagonals) from every tip of S is added.
void add_fine_tips(const Surface& S, const std::vector<FineTip>& fine_tips, double apart,
                   std::vector<GeodesicTip>& tips) {
  std::vector<char> claimed(fine_tips.size(), 0);
  for (const GeodesicTip& t : tips) {
    int best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (size_t f = 0; f < fine_tips.size(); ++f) {
      const double dd = (S.V.row(t.vertex).transpose() - fine_tips[f].position).norm();
      if (!claimed[f] && dd < bd) bd = dd, best = int(f);
    }
    if (best >= 0) claimed[best] = 1;
  }
  const size_t own = tips.size();
  for (size_t f = 0; f < fine_tips.size(); ++f) {
    if (claimed[f] || !std::isfinite(fine_tips[f].persistence)) continue;
    bool near = false;
    for (size_t q = 0; q < own; ++q)
      near = near ||
             (S.V.row(tips[q].vertex).transpose() - fine_tips[f].position).norm() <= apart * S.diag;
    if (near) continue;
    const int v = S.nearest(fine_tips[f].position);
    tips.push_back({v, fine_tips[f].persistence, v});
  }
}

// Whether a bone of the end branch of `leaf` (up to its first joint with other children)
// passes within `reach` of p.
bool passes_within(const Work& k, const std::vector<int>& nchild, int leaf,
                   const Eigen::Vector3d& p, double reach) {
  for (int x = leaf; k.parent[x] >= 0; x = k.parent[x]) {
    if (segment_distance(p, k.pos[k.parent[x]], k.pos[x]) <= reach) return true;
    if (nchild[k.parent[x]] != 1) break;
  }
  return false;
}

// The flat cut at an end (FitOptions::flat_cut_span): the patch of the end branch's region
// (`region`: per vertex, whether it belongs) grown from the vertex of `cap` whose normal
// faces most along `axis`. Whether it is a cut; its area centroid in `centroid`.
bool flat_cut(const Surface& S, const std::vector<char>& region, const std::vector<int>& cap,
              const Eigen::Vector3d& axis, double radius, const FitOptions& opt,
              Eigen::Vector3d& centroid) {
  int seed = -1;
  double facing = std::cos(M_PI / 4);  // at most 45 degrees off the branch
  for (int v : cap) {
    const double d = S.N.row(v).dot(axis);
    if (d > facing) facing = d, seed = v;
  }
  if (seed < 0) return false;
  const Eigen::Vector3d n0 = S.N.row(seed).transpose();
  std::vector<char> allowed = region;
  std::vector<int> patch = {seed};
  allowed[seed] = 0;
  for (size_t i = 0; i < patch.size(); ++i)
    for (int u : S.nb[patch[i]])
      if (allowed[u] && S.N.row(u).dot(n0) >= opt.flat_cut_normal_dot) {
        allowed[u] = 0;
        patch.push_back(u);
      }
  double area = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  for (int v : patch) {
    area += S.va[v];
    c += S.va[v] * S.V.row(v).transpose();
    n += S.va[v] * S.N.row(v).transpose();
  }
  if (!(area > 0) || !(n.norm() > 0)) return false;
  c /= area;
  n.normalize();
  double sq = 0;  // area-weighted squared distances from the patch's plane
  for (int v : patch) sq += S.va[v] * std::pow((S.V.row(v).transpose() - c).dot(n), 2);
  const double r = std::sqrt(area / M_PI);
  if (!(std::sqrt(sq / area) <= opt.flat_cut_rms * r && r >= opt.flat_cut_span * radius &&
        r >= opt.flat_cut_min_radius * S.diag))
    return false;
  centroid = c;
  return true;
}

// The area centroid of the surface within r of a tip (d: the geodesic distance from it);
// false when that holds no area.
bool cap_centroid(const Surface& S, const std::vector<double>& d, double r, Eigen::Vector3d& c) {
  c = Eigen::Vector3d::Zero();
  double ca = 0;
  for (int v = 0; v < S.V.rows(); ++v)
    if (d[v] <= r) c += S.va[v] * S.V.row(v).transpose(), ca += S.va[v];
  if (!(ca > 0)) return false;
  c /= ca;
  return true;
}

}  // namespace

void extend_leaves(const Surface& S, const WindingNumber& w, const Eigen::VectorXi& vertex_joint,
                   Work& k, const FitOptions& opt) {
  const int nj = int(k.pos.size());
  std::vector<int> nchild = child_counts(k);
  std::vector<std::vector<int>> region(nj);
  for (int v = 0; v < S.V.rows(); ++v) {
    int j = vertex_joint[v];
    if (j >= 0 && j < nj) region[j].push_back(v);
  }
  const std::vector<double> radii = region_radii(S, vertex_joint, k.pos);
  std::vector<Eigen::Vector3d> moved = k.pos;
  for (int leaf = 1; leaf < nj; ++leaf) {
    if (nchild[leaf] != 0 || region[leaf].empty()) continue;
    // The end branch: from the leaf up to the first joint with other children (or the root).
    std::vector<int> chain = {leaf};
    int top = k.parent[leaf];
    while (top > 0 && nchild[top] == 1) {
      chain.push_back(top);
      top = k.parent[top];
    }
    const Eigen::Vector3d base = k.pos[top], from = k.pos[leaf];
    const double radius = radii[leaf];
    if (!(radius > 0)) continue;
    std::vector<char> taken(S.V.rows(), 0);
    std::vector<int> verts;
    for (int j : chain)
      for (int v : region[j]) {
        verts.push_back(v);
        taken[v] = 1;
      }
    // The mesh beyond the leaf, within a cylinder around the last bone's direction and
    // connected to the leaf's region: contraction may have handed a limb's far end to
    // another region.
    const Eigen::Vector3d dir = (from - k.pos[k.parent[leaf]]).normalized();
    const double cyl = opt.beyond_radii * std::max(radius, radii[k.parent[leaf]]);
    auto beyond = [&](int v) {
      Eigen::Vector3d q = S.V.row(v).transpose() - from;
      double along = q.dot(dir);
      return along > 0 && (q - along * dir).norm() < cyl;
    };
    if (dir.allFinite()) {
      std::vector<int> front;
      for (int v : region[leaf])
        if (beyond(v)) front.push_back(v);
      for (size_t i = 0; i < front.size(); ++i)
        for (int u : S.nb[front[i]])
          if (!taken[u] && beyond(u)) {
            taken[u] = 1;
            verts.push_back(u);
            front.push_back(u);
          }
    }
    double far = -1;
    for (int v : verts) far = std::max(far, (S.V.row(v).transpose() - base).norm());
    // The cap: the vertices within cap_radii local radii of the largest distance from the
    // base (a band, not a ball around one vertex: broad ends like feet have no single tip).
    const double cap = std::min(opt.cap_radii * radius, 0.5 * far);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double ca = 0;
    std::vector<int> capped;
    for (int v : verts) {
      Eigen::Vector3d p = S.V.row(v).transpose();
      if ((p - base).norm() >= far - cap) {
        c += S.va[v] * p;
        ca += S.va[v];
        capped.push_back(v);
      }
    }
    if (!(ca > 0)) continue;
    c /= ca;
    Eigen::Vector3d cut;
    if (opt.flat_cut_span > 0 &&
        flat_cut(S, taken, capped, (c - base).normalized(), radius, opt, cut))
      c = cut;
    // Only outwards, unless the leaf is not (safely) inside: then to the cap centroid.
    if ((c - base).norm() <= (from - base).norm() && deep_inside(w, from, S.margin())) continue;
    const double f = inside_stretch(S, w, from, c);
    if (f > 0) moved[leaf] = from + f * (c - from);
  }
  k.pos = moved;
}

// A persistent geodesic tip with no leaf near it, inside the region of an end branch,
// pulls that branch's leaf to the tip's cap: the branch's region may also hold part of
// the body it hangs from (a thumb beside a fist), which the cap band of extend_leaves
// then averages in. A tip in the region of a junction or of the root, or of an end branch
// whose leaf covers another tip (camel's tail, which contraction joined to a hind leg),
// gets a new end branch to its cap from the junction (or root) at the top of that branch.
void leaves_to_tips(const Surface& S, const EdgeGraph& graph, const WindingNumber& w,
                    const Eigen::VectorXi& vertex_joint, Work& k, const FitOptions& opt,
                    const std::vector<FineTip>& fine_tips) {
  if (!(opt.tip_persistence > 0)) return;
  const int nj = int(k.pos.size());  // tips are matched against the leaves found before
  std::vector<int> nchild, only;     // per joint: its child count, its last child
  auto recount = [&] {
    nchild = child_counts(k);
    only.assign(k.pos.size(), -1);
    for (size_t q = 0; q < k.pos.size(); ++q)
      if (k.parent[q] >= 0) only[k.parent[q]] = int(q);
  };
  recount();
  GeodesicTipsOptions gopt;
  gopt.min_persistence = opt.tip_persistence * S.diag;
  gopt.plateau = opt.tip_plateau * S.diag;
  std::vector<GeodesicTip> tips = geodesic_tips(S.V, graph, gopt);
  std::vector<FineTip> strong;  // the fine tips may go lower, for drop_twigs
  for (const FineTip& t : fine_tips)
    if (t.persistence >= opt.tip_persistence * S.diag) strong.push_back(t);
  add_fine_tips(S, strong, opt.fine_tip_apart, tips);  // they claim by the maxima
  for (GeodesicTip& t : tips) t.vertex = t.centre;
  std::vector<char> taken(nj, 0);  // leaves that cover a tip
  for (const GeodesicTip& tip : tips) {
    const Eigen::Vector3d p = S.V.row(tip.vertex).transpose();
    const double reach = opt.tip_cover * std::min(tip.persistence, opt.tip_cover_cap * S.diag);
    bool covered = false;
    for (int j = 1; j < nj; ++j)
      if (nchild[j] == 0 && (k.pos[j] - p).norm() <= reach) covered = true, taken[j] = 1;
    if (covered) continue;
    // The leaf of the end branch whose region holds the tip, if any.
    const int holder = vertex_joint[tip.vertex];
    if (holder < 0 || holder >= nj) continue;
    int j = holder;
    if (k.parent[j] >= 0)
      while (nchild[j] == 1) j = only[j];
    const bool on_end_branch = k.parent[j] >= 0 && nchild[j] == 0 && !(j < nj && taken[j]);
    // An end branch whose bones pass within reach of a tip its interior holds (the tube of a
    // loop cut in two, knot1) already stands for it: pulling its leaf there would cut the
    // branch short.
    if (on_end_branch && holder != j && passes_within(k, nchild, j, p, reach)) continue;
    std::vector<int> prev;
    const std::vector<double> d = shortest_paths(graph, tip.vertex, &prev);
    Eigen::Vector3d c;
    if (!cap_centroid(S, d, opt.tip_cap * S.diag, c)) continue;
    if (!on_end_branch) {
      // No free end branch holds the tip (the crown above a bust's root, the far end of a
      // femur rooted at one end, a tail joined to a leg): a new one to its cap, from the
      // junction (or root) at the top of the holder's branch.
      Eigen::Vector3d in = c;
      if (!deep_inside(w, c, S.margin()) && !S.nudge_in(w, c, in)) continue;
      if (opt.max_joints > 0 && int(k.pos.size()) >= opt.max_joints) continue;
      int from = holder;
      while (k.parent[from] >= 0 && nchild[from] == 1) from = k.parent[from];
      c = in;
      j = k.add(c, from);
      recount();
    } else {
      // Straight out to the cap, or as far as that stays inside; where the way leaves the
      // mesh (a leaf on a knuckle beside the thumb) the leaf jumps to a cap inside: the
      // branch's joints below are placed anew and split_bone bends the bones.
      const double f = deep_inside(w, c, S.margin()) ? 1.0 : inside_stretch(S, w, k.pos[j], c);
      if (!(f > 0)) continue;
      k.pos[j] = k.pos[j] + f * (c - k.pos[j]);
    }
    // The branch's interior joints follow: spread along the surface path from the tip to
    // the branch's top, each at the middle of the mesh's cross-section there.
    std::vector<int> chain;  // interior joints, leaf side first
    int top = k.parent[j];
    while (top > 0 && nchild[top] == 1) chain.push_back(top), top = k.parent[top];
    while (int(chain.size()) < opt.tip_chain_joints &&  // new joints next to the top
           !(opt.max_joints > 0 && int(k.pos.size()) >= opt.max_joints)) {
      const int below = chain.empty() ? j : chain.back(), id = k.add(k.pos[top], top);
      k.parent[below] = id;
      chain.push_back(id);
    }
    recount();
    const int top_vertex = S.nearest(k.pos[top]), m = int(chain.size());
    std::vector<double> ts;  // evenly between the tip and the top
    for (int i = 0; i < m; ++i) ts.push_back(d[top_vertex] * (i + 1) / (m + 1));
    const std::vector<Eigen::Vector3d> x = band_joints(S, w, d, prev, top_vertex, k.pos[top],
                                                       k.pos[j], ts, 0.5 * d[top_vertex] / (m + 1));
    for (size_t i = 0; i < chain.size(); ++i) k.pos[chain[i]] = x[i];
  }
}

// The entry of `fused` for that joint, or null.
const FusedLeaf* find_fused(const std::vector<FusedLeaf>& fused, int joint) {
  for (const FusedLeaf& f : fused)
    if (f.joint == joint) return &f;
  return nullptr;
}

// twig_length: end branches shorter than that with no tip of twig_tip_persistence within
// twig_tip_reach of their leaf are flagged gone, but the last end branch of a junction and
// the fused leaves'. A tip counts only for the leaves nearest to it: one end keeps one twig.
void drop_twigs(const Surface& S, const EdgeGraph& graph, Work& k, const FitOptions& opt,
                const std::vector<FineTip>& fine_tips, const std::vector<FusedLeaf>& fused) {
  if (!(opt.twig_length > 0)) return;
  std::vector<Eigen::Vector3d> tips;
  for (const FineTip& t : fine_tips)
    if (t.persistence >= opt.twig_tip_persistence * S.diag) tips.push_back(t.position);
  if (fine_tips.empty()) {
    GeodesicTipsOptions gopt;
    gopt.min_persistence = opt.twig_tip_persistence * S.diag;
    for (const GeodesicTip& t : geodesic_tips(S.V, graph, gopt))
      tips.push_back(S.V.row(t.vertex).transpose());
  }
  std::vector<int> nchild = child_counts(k);
  auto is_leaf = [&](int j) { return nchild[j] == 0 && !k.gone[j] && k.parent[j] >= 0; };
  // Per tip: the distance to its nearest leaf (a horn's tip within reach of an ear's twig
  // still stands for the horn).
  std::vector<double> nearest_leaf(tips.size(), std::numeric_limits<double>::infinity());
  for (size_t t = 0; t < tips.size(); ++t)
    for (int j = 1; j < int(k.pos.size()); ++j)
      if (is_leaf(j)) nearest_leaf[t] = std::min(nearest_leaf[t], (tips[t] - k.pos[j]).norm());
  std::vector<int> drop;
  for (int leaf = 1; leaf < int(k.pos.size()); ++leaf) {
    if (!is_leaf(leaf)) continue;
    if (find_fused(fused, leaf)) continue;  // its tip is grown into a limb: no geodesic tip
    std::vector<int> branch = {leaf};       // the leaf up to its junction (or the root), exclusive
    int top = k.parent[leaf];
    while (top > 0 && nchild[top] == 1) branch.push_back(top), top = k.parent[top];
    double length = 0;
    for (int j : branch) length += (k.pos[j] - k.pos[k.parent[j]]).norm();
    if (nchild[top] < 2 || length >= opt.twig_length * S.diag) continue;
    bool tipped = false;
    for (size_t t = 0; t < tips.size(); ++t) {
      const double d = (tips[t] - k.pos[leaf]).norm();
      tipped = tipped || (d <= opt.twig_tip_reach * S.diag && d <= nearest_leaf[t]);
    }
    if (tipped) continue;
    drop.insert(drop.end(), branch.begin(), branch.end());
    --nchild[top];
  }
  for (int j : drop) k.gone[j] = 1;
}

// weak_tip_persistence: a leaf beside a weak fine tip goes to that tip's cap (FitOptions).
void leaves_to_weak_tips(const Surface& S, const EdgeGraph& graph, const WindingNumber& w, Work& k,
                         const FitOptions& opt, const std::vector<FineTip>& fine_tips,
                         const std::vector<FusedLeaf>& fused) {
  if (!(opt.weak_tip_persistence > 0)) return;
  const std::vector<int> nchild = child_counts(k);
  auto is_leaf = [&](int j) { return nchild[j] == 0 && !k.gone[j] && k.parent[j] >= 0; };
  const double low = opt.weak_tip_persistence * S.diag, high = opt.tip_persistence * S.diag;
  std::vector<std::pair<int, Eigen::Vector3d>> moves;  // decided on the leaves as they were
  for (int leaf = 1; leaf < int(k.pos.size()); ++leaf) {
    if (!is_leaf(leaf) || find_fused(fused, leaf)) continue;
    int best = -1;
    for (size_t t = 0; t < fine_tips.size(); ++t) {
      const FineTip& tip = fine_tips[t];
      const double d = (tip.position - k.pos[leaf]).norm();
      if (!(tip.persistence >= low && tip.persistence < high) || d > opt.weak_tip_reach * S.diag)
        continue;
      bool nearest = true;  // the tip's nearest leaf is this one
      for (int j = 1; j < int(k.pos.size()) && nearest; ++j)
        nearest = j == leaf || !is_leaf(j) || (tip.position - k.pos[j]).norm() >= d;
      if (nearest && (best < 0 || tip.persistence > fine_tips[best].persistence)) best = int(t);
    }
    if (best < 0) continue;
    const std::vector<double> d = shortest_paths(graph, S.nearest(fine_tips[best].position));
    Eigen::Vector3d c, in;
    if (!cap_centroid(S, d, opt.tip_cap * S.diag, c)) continue;
    if ((c - k.pos[leaf]).norm() <= opt.weak_tip_cover * S.diag) continue;
    if (!deep_inside(w, c, S.margin()) && S.nudge_in(w, c, in)) c = in;
    const double f = deep_inside(w, c, S.margin()) ? 1.0 : inside_stretch(S, w, k.pos[leaf], c);
    if (f > 0) moves.push_back({leaf, k.pos[leaf] + f * (c - k.pos[leaf])});
  }
  for (const auto& [j, p] : moves) k.pos[j] = p;
}

}  // namespace meshrig::fit_detail
