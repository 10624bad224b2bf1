// The fit's internals (core/fit.h is its interface): the surface and the joints it works
// on, and its steps, one file per family of rules. Not for use outside core/fit*.cpp.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "core/edge_graph.h"
#include "core/fast_marching.h"
#include "core/fit.h"
#include "core/winding_number.h"

namespace meshrig::fit_detail {

inline bool is_inside(const WindingNumber& w, const Eigen::Vector3d& p) {
  return std::abs(w(p)) > 0.5;
}

// Inside with a margin: p and the six points at distance r along the axes. The winding
// number is of the decimated proxy; the margin keeps joints inside the input mesh too.
inline bool deep_inside(const WindingNumber& w, const Eigen::Vector3d& p, double r) {
  if (!is_inside(w, p)) return false;
  for (int a = 0; a < 3; ++a)
    for (double sgn : {-1.0, 1.0}) {
      Eigen::Vector3d q = p;
      q[a] += sgn * r;
      if (!is_inside(w, q)) return false;
    }
  return true;
}

// The proxy mesh the fit works on: its normals, vertex areas, neighbours and diagonal.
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

// The joints being fitted, as a tree (parent -1: the root).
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

// core/fit.cpp: shared helpers and the last steps.
double inside_stretch(const Surface& S, const WindingNumber& w, const Eigen::Vector3d& from,
                      const Eigen::Vector3d& to);
std::vector<double> region_radii(const Surface& S, const Eigen::VectorXi& vertex_joint,
                                 const std::vector<Eigen::Vector3d>& pos);
std::vector<int> child_counts(const Work& k);
int outside_samples(const WindingNumber& w, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    int samples, double margin, Eigen::Vector3d* worst);
void split_bone(const Surface& S, const WindingNumber& w, Work& k, int child, int depth,
                const FitOptions& opt);
Skeleton collapse_merged(const Work& k, const std::vector<char>& merged,
                         Eigen::VectorXi& vertex_joint);

// core/fit_ends.cpp: leaves out to their caps and tips, tipless twigs dropped.
void extend_leaves(const Surface& S, const WindingNumber& w, const Eigen::VectorXi& vertex_joint,
                   Work& k, const FitOptions& opt);
void leaves_to_tips(const Surface& S, const EdgeGraph& graph, const WindingNumber& w,
                    const Eigen::VectorXi& vertex_joint, Work& k, const FitOptions& opt,
                    const std::vector<FineTip>& fine_tips);
const FusedLeaf* find_fused(const std::vector<FusedLeaf>& fused, int joint);
void drop_twigs(const Surface& S, const EdgeGraph& graph, Work& k, const FitOptions& opt,
                const std::vector<FineTip>& fine_tips, const std::vector<FusedLeaf>& fused);
void leaves_to_weak_tips(const Surface& S, const EdgeGraph& graph, const WindingNumber& w, Work& k,
                         const FitOptions& opt, const std::vector<FineTip>& fine_tips,
                         const std::vector<FusedLeaf>& fused);

// core/fit_chains.cpp: joints on the surface bands of geodesic distance from a leaf.
Eigen::Vector3d band_centroid(const Surface& S, const std::vector<double>& d, int start, double t,
                              double h, std::vector<char>& seen);
std::vector<int> path_to_source(const std::vector<int>& prev, int v);
int nearest_on_path(const std::vector<int>& path, const std::vector<double>& d, double t);
std::vector<Eigen::Vector3d> band_joints(const Surface& S, const WindingNumber& w,
                                         const std::vector<double>& d, const std::vector<int>& prev,
                                         int top_vertex, const Eigen::Vector3d& top,
                                         const Eigen::Vector3d& leaf, const std::vector<double>& ts,
                                         double h, bool shallow = false);
void band_chains(const Surface& S, DistanceFields& fields, const WindingNumber& w,
                 const Eigen::VectorXi& vertex_joint, Work& k, const FitOptions& opt,
                 const std::vector<FusedLeaf>& fused);

// core/fit_junctions.cpp: junctions merged and at their saddles, inner branches resampled.
void merge_junctions(const Surface& S, const Eigen::VectorXi& vertex_joint, Work& k,
                     const FitOptions& opt);
void junction_saddles(const Surface& S, DistanceFields& fields, const WindingNumber& w, Work& k,
                      const FitOptions& opt);
void resample_inner(const Surface& S, const Eigen::MatrixXi& F, const WindingNumber& w, Work& k,
                    const FitOptions& opt);

}  // namespace meshrig::fit_detail
