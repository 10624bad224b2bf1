#include "core/fit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <string>
#include <vector>

#include "core/closest_point.h"
#include "core/cross_section.h"
#include "core/edge_graph.h"
#include "core/error.h"
#include "core/fast_marching.h"
#include "core/geodesic_tips.h"
#include "core/point_grid.h"
#include "core/union_find.h"
#include "core/winding_number.h"

namespace meshrig {

namespace {

bool is_inside(const WindingNumber& w, const Eigen::Vector3d& p) { return std::abs(w(p)) > 0.5; }

// Inside with a margin: p and the six points at distance r along the axes. The winding
// number is of the decimated proxy; the margin keeps joints inside the input mesh too.
bool deep_inside(const WindingNumber& w, const Eigen::Vector3d& p, double r) {
  if (!is_inside(w, p)) return false;
  for (int a = 0; a < 3; ++a)
    for (double sgn : {-1.0, 1.0}) {
      Eigen::Vector3d q = p;
      q[a] += sgn * r;
      if (!is_inside(w, q)) return false;
    }
  return true;
}

struct Surface {
  const Eigen::MatrixXd& V;
  Eigen::MatrixXd N;   // #V by 3 unit outward vertex normals
  Eigen::VectorXd va;  // #V vertex areas
  double diag;

  std::vector<std::vector<int>> nb;  // vertex neighbours

  Surface(const Eigen::MatrixXd& V_, const Eigen::MatrixXi& F) : V(V_) {
    nb.resize(V.rows());
    for (int f = 0; f < F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        nb[F(f, c)].push_back(F(f, (c + 1) % 3));
        nb[F(f, (c + 1) % 3)].push_back(F(f, c));
      }
    for (auto& l : nb) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    N = Eigen::MatrixXd::Zero(V.rows(), 3);
    va = Eigen::VectorXd::Zero(V.rows());
    for (int f = 0; f < F.rows(); ++f) {
      Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      Eigen::Vector3d n = (b - a).cross(c - a);  // twice the area, outward
      for (int k = 0; k < 3; ++k) {
        N.row(F(f, k)) += n.transpose();
        va[F(f, k)] += n.norm() / 6.0;
      }
    }
    for (int v = 0; v < V.rows(); ++v) {
      double l = N.row(v).norm();
      if (l > 0) N.row(v) /= l;
    }
    diag = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  }

  double margin() const { return margin_diagonals * diag; }
  double margin_diagonals = 0.005;

  int nearest(const Eigen::Vector3d& q) const {
    return nearest(q, [](int) { return true; });
  }

  // The nearest vertex that `accept` takes (-1: none).
  template <class Accept>
  int nearest(const Eigen::Vector3d& q, Accept accept) const {
    int best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (int v = 0; v < V.rows(); ++v) {
      double d = (V.row(v).transpose() - q).squaredNorm();
      if (d < bd && accept(v)) {
        bd = d;
        best = v;
      }
    }
    return best;
  }

  // q moved inwards along the normal of its nearest surface vertex by the least multiple of
  // half the margin (at most 8 margins) that puts it inside by the margin. (The middle of
  // the chord, `medial`, can be far: from a sole it is up in the leg.)
  bool nudge_in(const WindingNumber& w, const Eigen::Vector3d& q, Eigen::Vector3d& out) const {
    const Eigen::Vector3d d = -N.row(nearest(q)).transpose();
    if (!(d.squaredNorm() > 0)) return false;
    for (int i = 1; i <= 16; ++i) {
      out = q + (0.5 * i * margin()) * d;
      if (deep_inside(w, out, margin())) return true;
    }
    return false;
  }

  // The middle of the chord through the mesh from the surface vertex nearest q, inwards
  // along its normal; false when no inside point is found.
  bool medial(const WindingNumber& w, const Eigen::Vector3d& q, Eigen::Vector3d& out) const {
    int p = nearest(q);
    Eigen::Vector3d o = V.row(p).transpose(), d = -N.row(p).transpose();
    if (!(d.squaredNorm() > 0)) return false;
    const double step = 0.0025 * diag, limit = 0.4 * diag;
    double first = -1, last = -1;
    for (double t = step; t <= limit; t += step) {
      bool in = is_inside(w, o + t * d);
      if (in) {
        if (first < 0) first = t;
        last = t;
      } else if (first >= 0) {
        break;
      }
    }
    if (first < 0) return false;
    out = o + 0.5 * (first + last) * d;
    return is_inside(w, out);
  }
};

// How far (0..1) from `from` towards `to`, in 32 steps, the first stretch inside the mesh
// by the margin reaches (from itself may be outside; the move never crosses a gap).
double inside_stretch(const Surface& S, const WindingNumber& w, const Eigen::Vector3d& from,
                      const Eigen::Vector3d& to) {
  double f = 0;
  for (int step = 1; step <= 32; ++step) {
    const bool in = deep_inside(w, Eigen::Vector3d(from + (step / 32.0) * (to - from)), S.margin());
    if (in) f = step / 32.0;
    else if (f > 0) break;
  }
  return f;
}

struct Work {
  std::vector<Eigen::Vector3d> pos;
  std::vector<int> parent;
  std::vector<char> gone;  // per joint: replaced; merged into its parent at the end

  // A new joint below `par`; its index.
  int add(const Eigen::Vector3d& p, int par) {
    pos.push_back(p);
    parent.push_back(par);
    gone.push_back(0);
    return int(pos.size()) - 1;
  }
};

// Per joint: the area-weighted mean distance of its mesh region (vertex_joint) to it.
std::vector<double> region_radii(const Surface& S, const Eigen::VectorXi& vertex_joint,
                                 const std::vector<Eigen::Vector3d>& pos) {
  const int n = int(pos.size());
  std::vector<double> radius(n, 0.0), area(n, 0.0);
  for (int v = 0; v < S.V.rows(); ++v) {
    const int j = vertex_joint[v];
    if (j < 0 || j >= n) continue;
    area[j] += S.va[v];
    radius[j] += S.va[v] * (S.V.row(v).transpose() - pos[j]).norm();
  }
  for (int j = 0; j < n; ++j) radius[j] = area[j] > 0 ? radius[j] / area[j] : 0.0;
  return radius;
}

std::vector<int> child_counts(const Work& k) {
  std::vector<int> c(k.pos.size(), 0);
  for (size_t j = 0; j < k.pos.size(); ++j)
    if (k.parent[j] >= 0 && !k.gone[j]) ++c[k.parent[j]];
  return c;
}

int outside_samples(const WindingNumber& w, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int samples,
                    double margin, Eigen::Vector3d* worst) {
  int out = 0, run = 0, best_run = 0;
  for (int k = 1; k < samples; ++k) {
    Eigen::Vector3d q = a + (b - a) * (double(k) / samples);
    if (margin > 0 ? !deep_inside(w, q, margin) : !is_inside(w, q)) {
      ++out;
      ++run;
      if (run > best_run) {
        best_run = run;
        // The middle of the longest outside run so far.
        if (worst) *worst = a + (b - a) * ((k - 0.5 * (run - 1)) / samples);
      }
    } else {
      run = 0;
    }
  }
  return out;
}

void extend_leaves(const Surface& S, const WindingNumber& w, const Eigen::VectorXi& vertex_joint, Work& k,
                   const FitOptions& opt) {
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
      for (int v : region[j]) { verts.push_back(v); taken[v] = 1; }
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
    for (int v : verts) {
      Eigen::Vector3d p = S.V.row(v).transpose();
      if ((p - base).norm() >= far - cap) { c += S.va[v] * p; ca += S.va[v]; }
    }
    if (!(ca > 0)) continue;
    c /= ca;
    // Only outwards, unless the leaf is not (safely) inside: then to the cap centroid.
    if ((c - base).norm() <= (from - base).norm() && deep_inside(w, from, S.margin())) continue;
    const double f = inside_stretch(S, w, from, c);
    if (f > 0) moved[leaf] = from + f * (c - from);
  }
  k.pos = moved;
}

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
                                         double h, bool shallow = false) {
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
  std::vector<int> nchild, only;       // per joint: its child count, its last child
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
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double ca = 0;
    for (int v = 0; v < S.V.rows(); ++v)
      if (d[v] <= opt.tip_cap * S.diag) c += S.va[v] * S.V.row(v).transpose(), ca += S.va[v];
    if (!(ca > 0)) continue;
    c /= ca;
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
// the fused leaves'.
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
  std::vector<int> drop;
  for (int leaf = 1; leaf < int(k.pos.size()); ++leaf) {
    if (nchild[leaf] != 0 || k.gone[leaf] || k.parent[leaf] < 0) continue;
    if (find_fused(fused, leaf)) continue;  // its tip is grown into a limb: no geodesic tip
    std::vector<int> branch = {leaf};  // the leaf up to its junction (or the root), exclusive
    int top = k.parent[leaf];
    while (top > 0 && nchild[top] == 1) branch.push_back(top), top = k.parent[top];
    double length = 0;
    for (int j : branch) length += (k.pos[j] - k.pos[k.parent[j]]).norm();
    if (nchild[top] < 2 || length >= opt.twig_length * S.diag) continue;
    bool tipped = false;
    for (const Eigen::Vector3d& t : tips)
      tipped = tipped || (t - k.pos[leaf]).norm() <= opt.twig_tip_reach * S.diag;
    if (tipped) continue;
    drop.insert(drop.end(), branch.begin(), branch.end());
    --nchild[top];
  }
  for (int j : drop) k.gone[j] = 1;
}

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

// Geodesic distances (with shortest-path trees) from surface vertices, each computed once:
// the junction saddles (and the band chains, when they do not march) both start from the
// leaves, which stay put between them. Along edges (Dijkstra), or with the mesh given, by
// fast marching.
class DistanceFields {
 public:
  explicit DistanceFields(const EdgeGraph& graph, const Eigen::MatrixXd* V = nullptr,
                          const Eigen::MatrixXi* F = nullptr)
      : graph_(graph), V_(V), F_(F) {
    if (V_ && F_) faces_ = vertex_faces(*F_, V_->rows());
  }

  // Not kept: from source, around the blocked vertices.
  std::vector<double> compute(int source, std::vector<int>* prev,
                              const std::vector<char>* blocked = nullptr) const {
    if (V_ && F_) return fast_marching(*V_, *F_, faces_, source, prev, blocked);
    return shortest_paths(graph_, source, prev, blocked);
  }

  // From several sources at their starting distances: by fast marching only (false when
  // constructed without the mesh).
  bool compute(const std::vector<std::pair<int, double>>& sources, std::vector<double>& d,
               std::vector<int>* prev, const std::vector<char>* blocked) const {
    if (!(V_ && F_)) return false;
    d = fast_marching(*V_, *F_, faces_, sources, prev, blocked);
    return true;
  }
  const Eigen::MatrixXi* faces() const { return F_; }

  struct Field {
    std::vector<double> d;
    std::vector<int> prev;
    std::vector<int> farthest_first;  // the vertices by decreasing d, when asked for
  };

  const Field& from(int source) { return get(source); }

  const std::vector<int>& farthest_first(int source) {
    Field& f = get(source);
    if (f.farthest_first.empty()) {
      f.farthest_first.resize(f.d.size());
      std::iota(f.farthest_first.begin(), f.farthest_first.end(), 0);
      std::stable_sort(f.farthest_first.begin(), f.farthest_first.end(),
                       [&](int a, int b) { return f.d[a] > f.d[b]; });
    }
    return f.farthest_first;
  }

 private:
  Field& get(int source) {
    auto [it, fresh] = fields_.try_emplace(source);
    if (fresh) it->second.d = compute(source, &it->second.prev);
    return it->second;
  }

  const EdgeGraph& graph_;
  const Eigen::MatrixXd* V_;
  const Eigen::MatrixXi* F_;
  std::vector<std::vector<int>> faces_;  // per vertex, when marching
  std::map<int, Field> fields_;
};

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
// band: the nearest along the bones, then (tie > 0) the others within (1 + tie) times its
// length, nearest first; empty when there is none.
std::vector<int> near_leaves(const Work& k, const std::vector<std::vector<int>>& nb, int from,
                             int first, double tie) {
  std::vector<int> out;
  const std::vector<std::pair<double, int>> found = leaves_by_length(k, nb, from, first);
  for (size_t i = 0; i < found.size(); ++i)
    if (i == 0 || (tie > 0 && found[i].first <= (1 + tie) * found.front().first))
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

// junction_saddle_width: each junction moves to the mean of its branches' saddle bands
// (FitOptions), when that is inside the mesh.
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
    for (int first : nb[J]) near.push_back(near_leaves(k, nb, J, first, opt.junction_leaf_tie));
    if (std::any_of(near.begin(), near.end(), [](const auto& l) { return l.empty(); })) continue;
    std::vector<int> leaf;
    for (const auto& l : near) leaf.push_back(l.front());
    std::vector<int> source;  // each leaf's nearest surface vertex
    for (int l : leaf) source.push_back(S.nearest(k.pos[l]));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    size_t found = 0;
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
        c += band_centroid(S, d, saddle, d[saddle], opt.junction_saddle_width * S.diag, seen);
        ++count;
      }
      if (!(count > 0)) break;
      sum += c / count;
      ++found;
    }
    if (found < leaf.size()) continue;
    const Eigen::Vector3d p = sum / double(found);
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

void split_bone(const Surface& S, const WindingNumber& w, Work& k, int child, int depth, const FitOptions& opt) {
  if (depth <= 0) return;
  if (opt.max_joints > 0 && int(k.pos.size()) >= opt.max_joints) return;
  const int par = k.parent[child];
  Eigen::Vector3d worst = k.pos[child];
  const double margin = opt.sample_margin * S.diag;
  int out = outside_samples(w, k.pos[par], k.pos[child], opt.bone_samples, margin, &worst);
  if (out == 0) return;
  Eigen::Vector3d m;
  if (!S.medial(w, worst, m) || !deep_inside(w, m, S.margin())) return;
  if (opt.split_reach > 0 &&
      (m - worst).norm() > opt.split_reach * (k.pos[child] - k.pos[par]).norm())
    return;
  // Keep the split only if the two halves leave the mesh less (at the same sample density).
  int after = outside_samples(w, k.pos[par], m, opt.bone_samples, margin, nullptr) +
              outside_samples(w, m, k.pos[child], opt.bone_samples, margin, nullptr);
  if (after >= 2 * out) return;
  const int id = k.add(m, par);
  k.parent[child] = id;
  split_bone(S, w, k, id, depth - 1, opt);
  split_bone(S, w, k, child, depth - 1, opt);
}

// The skeleton of k without the joints flagged in `merged`: their children and mesh regions
// go to the nearest kept ancestor; ordered and named (order_and_name), vertex_joint renumbered.
Skeleton collapse_merged(const Work& k, const std::vector<char>& merged,
                         Eigen::VectorXi& vertex_joint) {
  const int n = int(k.pos.size());
  auto kept = [&](int j) {
    while (merged[j]) j = k.parent[j];
    return j;
  };
  std::vector<int> compact(n, -1);
  Skeleton out;
  for (int j = 0; j < n; ++j)
    if (!merged[j]) compact[j] = int(out.joints.size()), out.joints.push_back(Joint{});
  for (int j = 0; j < n; ++j) {
    if (merged[j]) continue;
    Joint& J = out.joints[compact[j]];
    J.parent = k.parent[j] < 0 ? -1 : compact[kept(k.parent[j])];
    J.position = k.pos[j];
  }
  const std::vector<int> new_index = order_and_name(out);
  for (Eigen::Index v = 0; v < vertex_joint.size(); ++v)
    if (vertex_joint[v] >= 0) vertex_joint[v] = new_index[compact[kept(vertex_joint[v])]];
  return out;
}

}  // namespace

std::vector<int> order_and_name(Skeleton& s) {
  const int n = int(s.joints.size());
  std::vector<std::vector<int>> children(n);
  int root = 0;
  for (int j = 0; j < n; ++j) {
    if (s.joints[j].parent >= 0) children[s.joints[j].parent].push_back(j);
    else root = j;
  }
  // Subtree bone length, for the order of branches.
  std::vector<double> subtree(n, 0.0);
  {
    std::vector<int> order = {root};
    for (size_t i = 0; i < order.size(); ++i)
      for (int c : children[order[i]]) order.push_back(c);
    for (auto it = order.rbegin(); it != order.rend(); ++it)
      for (int c : children[*it])
        subtree[*it] += subtree[c] + (s.joints[c].position - s.joints[*it].position).norm();
  }
  auto key = [&](int j) { return int(children[j].size()) != 1 || j == root; };
  std::vector<int> new_index(n, -1), order = {root};
  std::vector<std::string> names(n);
  names[root] = "root";
  new_index[root] = 0;
  std::queue<int> keys;
  keys.push(root);
  int b = 0;
  while (!keys.empty()) {
    int q = keys.front();
    keys.pop();
    std::vector<int> kids = children[q];
    std::stable_sort(kids.begin(), kids.end(), [&](int x, int y) {
      double sx = subtree[x] + (s.joints[x].position - s.joints[q].position).norm();
      double sy = subtree[y] + (s.joints[y].position - s.joints[q].position).norm();
      return sx > sy;
    });
    for (int c : kids) {
      ++b;
      int i = c, kk = 0;
      while (true) {
        ++kk;
        new_index[i] = int(order.size());
        order.push_back(i);
        names[i] = "limb_" + std::to_string(b) + "_" +
                   (children[i].empty() ? std::string("end") : std::to_string(kk));
        if (key(i)) break;
        i = children[i][0];
      }
      keys.push(i);
    }
  }
  Skeleton out;
  for (int j : order) {
    Joint J = s.joints[j];
    J.name = names[j];
    J.parent = J.parent < 0 ? -1 : new_index[J.parent];
    out.joints.push_back(J);
  }
  s = out;
  return new_index;
}

void validate(const FitOptions& o) {
  auto bad = [](const std::string& what) { throw Error(ErrorCode::invalid_options, what); };
  if (!(o.chain_spacing == 0 || (o.chain_spacing >= 0.01 && o.chain_spacing <= 1)))
    bad("chain_spacing must be 0 (off) or in 0.01..1");
  if (!(o.chain_top_gap >= 0 && o.chain_top_gap <= 1)) bad("chain_top_gap must be in 0..1");
  if (!(o.tip_plateau == 0 || (o.tip_plateau >= 0.001 && o.tip_plateau <= 0.1)))
    bad("tip_plateau must be 0 (off) or in 0.001..0.1");
  if (!(o.inner_end_gap >= 0 && o.inner_end_gap <= 1)) bad("inner_end_gap must be in 0..1");
  if (!(o.junction_merge_radii == 0 ||
        (o.junction_merge_radii >= 0.1 && o.junction_merge_radii <= 5)))
    bad("junction_merge_radii must be 0 (off) or in 0.1..5");
  if (!(o.junction_saddle_width == 0 ||
        (o.junction_saddle_width >= 0.001 && o.junction_saddle_width <= 0.1)))
    bad("junction_saddle_width must be 0 (off) or in 0.001..0.1");
  if (!(o.chain_top_anchor >= 0 && o.chain_top_anchor <= 2))
    bad("chain_top_anchor must be in 0..2");
  if (!(o.split_reach == 0 || (o.split_reach >= 0.1 && o.split_reach <= 10)))
    bad("split_reach must be 0 (off) or in 0.1..10");
  if (!(o.min_bone >= 0.0001 && o.min_bone <= 0.05)) bad("min_bone must be in 0.0001..0.05");
  if (!(o.medial_reach == 0 || (o.medial_reach >= 0.01 && o.medial_reach <= 1)))
    bad("medial_reach must be 0 (off) or in 0.01..1");
  if (!(o.junction_leaf_tie >= 0 && o.junction_leaf_tie <= 0.5))
    bad("junction_leaf_tie must be in 0..0.5");
  if (!(o.chain_cut_radii == 0 || (o.chain_cut_radii >= 1 && o.chain_cut_radii <= 100)))
    bad("chain_cut_radii must be 0 (off) or in 1..100");
  if (o.chain_cut_radii > 0 && !o.chain_fast_marching)
    bad("chain_cut_radii needs chain_fast_marching");
  if (!(o.inner_section_reach == 0 ||
        (o.inner_section_reach >= 0.01 && o.inner_section_reach <= 1)))
    bad("inner_section_reach must be 0 (off) or in 0.01..1");
  if (!(o.twig_length == 0 || (o.twig_length >= 0.01 && o.twig_length <= 1)))
    bad("twig_length must be 0 (off) or in 0.01..1");
  if (!(o.twig_tip_persistence >= 0.001 && o.twig_tip_persistence <= 1))
    bad("twig_tip_persistence must be in 0.001..1");
  if (!(o.twig_tip_reach >= 0.001 && o.twig_tip_reach <= 1))
    bad("twig_tip_reach must be in 0.001..1");
}

void fit_to_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const WindingNumber& inside,
                 Eigen::VectorXi& vertex_joint, Skeleton& s, const FitOptions& opt,
                 const std::vector<FineTip>& fine_tips, const std::vector<FusedLeaf>& fused) {
  if (s.joints.size() < 2) return;
  Surface S(V, F);
  S.margin_diagonals = opt.margin;
  Work k;
  for (const auto& j : s.joints) k.add(j.position, j.parent);
  extend_leaves(S, inside, vertex_joint, k, opt);
  const EdgeGraph graph = edge_graph(V, F);
  leaves_to_tips(S, graph, inside, vertex_joint, k, opt, fine_tips);
  drop_twigs(S, graph, k, opt, fine_tips, fused);
  merge_junctions(S, vertex_joint, k, opt);
  DistanceFields fields(graph);  // from the leaves
  junction_saddles(S, fields, inside, k, opt);
  const bool march = opt.chain_fast_marching;
  DistanceFields marched(graph, march ? &V : nullptr, march ? &F : nullptr);
  band_chains(S, march ? marched : fields, inside, vertex_joint, k, opt, fused);
  resample_inner(S, F, inside, k, opt);
  const std::vector<int> nchild = child_counts(k);
  for (size_t j = 0; j < k.pos.size(); ++j) {
    Eigen::Vector3d m;
    if (deep_inside(inside, k.pos[j], S.margin())) continue;
    // To the chord's middle when that is near (a joint's own cross-section); a leaf, or a
    // joint whose chord runs along a limb (from a sole, a crotch), only steps in.
    Eigen::Vector3d mid;
    const bool has_mid = S.medial(inside, k.pos[j], mid);
    const bool near = has_mid && (!(opt.medial_reach > 0) ||
                                  (mid - k.pos[j]).norm() <= opt.medial_reach * S.diag);
    if (nchild[j] != 0 && near)
      k.pos[j] = mid;
    else if (S.nudge_in(inside, k.pos[j], m))
      k.pos[j] = m;
    else if (has_mid)
      k.pos[j] = mid;
  }
  const int before = int(k.pos.size());
  for (int j = 0; j < before; ++j)
    if (k.parent[j] >= 0 && !k.gone[j]) split_bone(S, inside, k, j, opt.max_split_depth, opt);
  // Joints on (or next to) their parent merge into it: their children and mesh regions
  // go to the nearest kept ancestor.
  const int n = int(k.pos.size());
  std::vector<char> merged(n, 0);
  for (int j = 0; j < n; ++j)
    merged[j] = k.parent[j] >= 0 &&
                (k.gone[j] || (k.pos[j] - k.pos[k.parent[j]]).norm() < opt.min_bone * S.diag);
  s = collapse_merged(k, merged, vertex_joint);
}

namespace {

// The input surface as seen from a point: its nearest vertex (uniform grid) and that
// vertex's area-weighted normal; depth > 0 below the surface.
class InputSurface {
 public:
  InputSurface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F)
      : V_(V), grid_(V, cell_size(V)), N_(Eigen::MatrixXd::Zero(V.rows(), 3)) {
    for (int f = 0; f < F.rows(); ++f) {
      Eigen::Vector3d x = V.row(F(f, 0)), y = V.row(F(f, 1)), z = V.row(F(f, 2));
      Eigen::RowVector3d n = (y - x).cross(z - x).transpose();
      for (int c = 0; c < 3; ++c) N_.row(F(f, c)) += n;
    }
  }
  // Signed depth of p below the surface at its nearest vertex; its normal in n.
  double depth(const Eigen::Vector3d& p, Eigen::Vector3d& n) const {
    const int best = grid_.nearest(p, [](int) { return true; });
    n = N_.row(best).transpose();
    if (n.norm() > 0) n.normalize();
    return (V_.row(best).transpose() - p).dot(n);
  }

 private:
  // About four vertices per cell along the bounding box's longest side, cubed.
  static double cell_size(const Eigen::MatrixXd& V) {
    const double ext = (V.colwise().maxCoeff() - V.colwise().minCoeff()).maxCoeff();
    return std::max(ext / std::max(1.0, std::cbrt(double(V.rows()) / 4.0)), 1e-12);
  }
  const Eigen::MatrixXd& V_;
  PointGrid grid_;
  Eigen::MatrixXd N_;
};

// Samples of bone a -> b below `min_depth`; the shallowest of them in worst.
int shallow_samples(const InputSurface& S, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    int samples, double min_depth, Eigen::Vector3d* worst,
                    Eigen::Vector3d* worst_normal, double* worst_depth) {
  int out = 0;
  double low = std::numeric_limits<double>::infinity();
  for (int k = 1; k < samples; ++k) {
    Eigen::Vector3d q = a + (b - a) * (double(k) / samples), n;
    double d = S.depth(q, n);
    if (d >= min_depth) continue;
    ++out;
    if (d < low) {
      low = d;
      if (worst) *worst = q, *worst_normal = n, *worst_depth = d;
    }
  }
  return out;
}

}  // namespace

int keep_inside_input(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                      const WindingNumber& inside, Eigen::VectorXi& vertex_joint, Skeleton& s,
                      const FitOptions& opt) {
  const int nj = int(s.joints.size());
  if (nj == 0 || V.rows() == 0) return 0;
  const double diag = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const double m = opt.input_margin * diag;
  const InputSurface S(V, F);
  int moved = 0;
  for (auto& J : s.joints) {
    Eigen::Vector3d n;
    const double depth = S.depth(J.position, n);
    if (depth >= m || !(n.norm() > 0)) continue;
    const Eigen::Vector3d q = J.position - (m - depth) * n;
    if (!is_inside(inside, q)) continue;
    J.position = q;
    ++moved;
  }
  // Bones that leave the input get a joint at their shallowest sample, pushed in to the
  // margin, when that reduces the outside samples (as split_bone does on the proxy).
  Work k;
  for (const auto& J : s.joints) k.add(J.position, J.parent);
  std::function<void(int, int)> split = [&](int child, int depth) {
    if (depth <= 0 || (opt.max_joints > 0 && int(k.pos.size()) >= opt.max_joints)) return;
    const int par = k.parent[child];
    Eigen::Vector3d worst, wn;
    double wd = 0;
    int out = shallow_samples(S, k.pos[par], k.pos[child], opt.bone_samples, 0.0, &worst, &wn, &wd);
    // Only bones just outside: what the proxy's fit missed, not a cut across a gap (the
    // nearest vertex may then lie on another part).
    if (out == 0 || !(wn.norm() > 0) || wd < -opt.margin * diag) return;
    const Eigen::Vector3d q = worst - (m - wd) * wn;
    const double min_bone = opt.min_bone * diag;
    if (!is_inside(inside, q) || (q - k.pos[par]).norm() < min_bone ||
        (q - k.pos[child]).norm() < min_bone)
      return;
    int after =
        shallow_samples(S, k.pos[par], q, opt.bone_samples, 0.0, nullptr, nullptr, nullptr) +
        shallow_samples(S, q, k.pos[child], opt.bone_samples, 0.0, nullptr, nullptr, nullptr);
    if (after >= 2 * out) return;
    const int id = k.add(q, par);
    k.parent[child] = id;
    ++moved;
    split(id, depth - 1);
    split(child, depth - 1);
  };
  for (int j = 0; j < nj; ++j)
    if (k.parent[j] >= 0) split(j, opt.max_split_depth);
  // An end bone mostly outside the input (a leaf placed in a part of the proxy the input
  // does not have, such as a flattened tail) merges into its parent.
  const int n = int(k.pos.size());
  std::vector<char> dropped(n, 0);
  bool any_dropped = false;
  const std::vector<int> nchild = child_counts(k);
  for (int j = 0, kept = n; j < n; ++j) {
    if (k.parent[j] < 0 || nchild[j] != 0 || kept <= 2) continue;
    const int out = shallow_samples(S, k.pos[k.parent[j]], k.pos[j], opt.bone_samples, 0.0,
                                    nullptr, nullptr, nullptr);
    if (2 * out > opt.bone_samples - 1) dropped[j] = 1, any_dropped = true, --kept, ++moved;
  }
  if (n == nj && !any_dropped) {
    for (int j = 0; j < nj; ++j) s.joints[j].position = k.pos[j];
    return moved;
  }
  s = collapse_merged(k, dropped, vertex_joint);
  return moved;
}

}  // namespace meshrig
