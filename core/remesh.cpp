#include "core/remesh.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "core/closest_point.h"
#include "core/contraction.h"  // signed_volume
#include "core/error.h"
#include "core/point_grid.h"

namespace meshrig {

namespace {

using Vec3 = Eigen::Vector3d;

// Half-edges as corners: face f owns half-edges 3f, 3f+1, 3f+2; half-edge h runs from
// vertex C[h] to C[next(h)].
inline int next(int h) {
  return h % 3 == 2 ? h - 2 : h + 1;
}
inline int prev(int h) {
  return h % 3 == 0 ? h + 2 : h - 1;
}

class Remesher {
 public:
  Remesher(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const ClosestPointTree& tree)
      : tree_(tree) {
    const int n = int(V.rows()), nf = int(F.rows());
    P_.resize(n);
    for (int i = 0; i < n; ++i) P_[i] = V.row(i).transpose();
    C_.resize(3 * size_t(nf));
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        if (v < 0 || v >= n)
          throw Error(ErrorCode::malformed_file,
                      "remesh: face " + std::to_string(f) + " has a vertex index out of range");
        C_[3 * f + k] = v;
      }
    for (int f = 0; f < nf; ++f)
      if (C_[3 * f] == C_[3 * f + 1] || C_[3 * f + 1] == C_[3 * f + 2] ||
          C_[3 * f] == C_[3 * f + 2])
        throw Error(ErrorCode::malformed_file,
                    "remesh: face " + std::to_string(f) + " repeats a vertex");
    // Opposites: each vertex's outgoing half-edges in a compressed list (by half-edge
    // index); the opposite of a -> b is the one of b's that goes to a.
    const int nh = 3 * nf;
    std::vector<int> start(n + 1, 0), out(nh);
    for (int h = 0; h < nh; ++h) ++start[C_[h] + 1];
    for (int v = 0; v < n; ++v) start[v + 1] += start[v];
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int h = 0; h < nh; ++h) out[fill[C_[h]]++] = h;
    }
    O_.assign(nh, -1);
    for (int h = 0; h < nh; ++h) {
      const int a = C_[h], b = C_[next(h)];
      int found = -1, same = 0;
      for (int k = start[b]; k < start[b + 1]; ++k)
        if (C_[next(out[k])] == a) {
          if (found >= 0) same = 2;
          found = out[k];
        }
      for (int k = start[a]; k < start[a + 1]; ++k) same += C_[next(out[k])] == b;
      if (same > 1)
        throw Error(ErrorCode::non_manifold,
                    "remesh: an edge is used twice in the same direction (non-manifold or "
                    "inconsistently oriented)");
      if (found < 0) throw Error(ErrorCode::open_mesh, "remesh: the mesh has boundary edges");
      O_[h] = found;
    }
    VH_.assign(n, -1);
    deg_.assign(n, 0);
    std::vector<int> corners(n, 0);
    for (int h = nh; h-- > 0;) {
      VH_[C_[h]] = h;
      ++corners[C_[h]];
    }
    for (int v = 0; v < n; ++v) {
      if (VH_[v] < 0) continue;
      int k = 0, h = VH_[v];
      do {
        ++k;
        h = O_[prev(h)];
      } while (h != VH_[v] && k <= corners[v]);
      if (k != corners[v])
        throw Error(ErrorCode::non_manifold,
                    "remesh: vertex " + std::to_string(v) + " is non-manifold (more than one fan)");
      deg_[v] = k;
      ++alive_;
    }
    tri_.assign(n, -1);
    s_.assign(n, 1.0);
    for (int v = 0; v < n; ++v)
      if (VH_[v] >= 0) tri_[v] = VH_[v] / 3;
  }

  void set_length(double L, double max_error) {
    L_ = L;
    max_error2_ = max_error * L * max_error * L;
    hi2_ = (4.0 / 3.0 * L) * (4.0 / 3.0 * L);
    lo2_ = (4.0 / 5.0 * L) * (4.0 / 5.0 * L);
  }
  int vertices() const { return alive_; }

  // Curvature-adaptive scales: at each vertex the largest normal curvature k along its
  // edges (2 |n . e| / |e|^2), measured on the current mesh (the input in the first round,
  // then at the scale of L whatever the input's resolution), gives the edge length
  // L min(1, sqrt(c / (k L))), at least min_scale L; two rounds of averaging with the
  // neighbours grade the change.
  void update_scales(double c, double min_scale) {
    const int n = int(P_.size()), nf = int(C_.size() / 3);
    std::vector<Vec3> N(n, Vec3::Zero());
    for (int f = 0; f < nf; ++f) {
      if (C_[3 * f] < 0) continue;
      const int a = C_[3 * f], b = C_[3 * f + 1], cc = C_[3 * f + 2];
      const Vec3 nn = (P_[b] - P_[a]).cross(P_[cc] - P_[a]);
      for (int v : {a, b, cc}) N[v] += nn;
    }
    std::vector<double> t(n, 1.0);
    for (int v = 0; v < n; ++v) {
      if (VH_[v] < 0) continue;
      const double ln = N[v].norm();
      if (!(ln > 0)) continue;
      double k = 0;
      int e = VH_[v];
      do {
        const Vec3 d = P_[C_[next(e)]] - P_[v];
        const double l2 = d.squaredNorm();
        if (l2 > 0) k = std::max(k, 2 * std::abs(N[v].dot(d)) / (ln * l2));
        e = O_[prev(e)];
      } while (e != VH_[v]);
      t[v] = k * L_ > c ? std::max(min_scale, std::sqrt(c / (k * L_))) : 1.0;
    }
    for (int pass = 0; pass < 2; ++pass) {
      for (int v = 0; v < n; ++v) {
        if (VH_[v] < 0) continue;
        double sum = 0;
        int cnt = 0, e = VH_[v];
        do {
          sum += t[C_[next(e)]];
          ++cnt;
          e = O_[prev(e)];
        } while (e != VH_[v]);
        s_[v] = 0.5 * (t[v] + sum / cnt);
      }
      t = s_;
    }
  }

  // One Botsch-Kobbelt round.
  void round() {
    split_long();
    collapse_short();
    compact();
    flip_valences();
    relax_and_project();
  }

  // Vertices on the surface put convex parts' faces inside it (and concave ones outside):
  // for a quadratic surface the mean gap over a triangle is 3/4 of the gap at its centroid,
  // so each vertex moves along its normal by 3/4 of its faces' area-weighted mean centroid
  // gap (at most max_offset), which keeps the enclosed volume to second order.
  void offset_for_volume(double max_offset) {
    compact();
    const int n = int(P_.size()), nf = int(C_.size() / 3);
    std::vector<double> gap(n, 0.0), weight(n, 0.0);
    normal_.assign(n, Vec3::Zero());
    for (int f = 0; f < nf; ++f) {
      const int a = C_[3 * f], b = C_[3 * f + 1], c = C_[3 * f + 2];
      const Vec3 nn = (P_[b] - P_[a]).cross(P_[c] - P_[a]);
      const double ar = nn.norm();
      if (!(ar > 0)) continue;
      const Vec3 centroid = (P_[a] + P_[b] + P_[c]) / 3;
      Vec3 q;
      int face = -1;
      tree_.closest(centroid, q, face, &nn, tri_[a], 4 * L_ * L_);
      if (face < 0) continue;
      const double s = (q - centroid).dot(nn) / ar;
      for (int v : {a, b, c}) {
        gap[v] += ar * s;
        weight[v] += ar;
        normal_[v] += nn;
      }
    }
    for (int v = 0; v < n; ++v) {
      const double ln = normal_[v].norm();
      if (!(weight[v] > 0) || !(ln > 0)) continue;
      const double d = std::clamp(0.75 * gap[v] / weight[v], -max_offset, max_offset);
      P_[v] += d / ln * normal_[v];
    }
  }

  void output(Eigen::MatrixXd& RV, Eigen::MatrixXi& RF) {
    compact();
    RV.resize(int(P_.size()), 3);
    for (size_t v = 0; v < P_.size(); ++v) RV.row(v) = P_[v].transpose();
    RF.resize(int(C_.size() / 3), 3);
    for (size_t f = 0; f < C_.size() / 3; ++f)
      for (int k = 0; k < 3; ++k) RF(f, k) = C_[3 * f + k];
  }

 private:
  void link(int a, int b) {
    O_[a] = b;
    O_[b] = a;
  }
  bool dead(int h) const { return C_[h] < 0; }
  static double sq(double x) { return x * x; }
  // The squared scale of edge (a, b): its target length over L, squared.
  double scale2(int a, int b) const { return sq(0.5 * (s_[a] + s_[b])); }

  // Splits the edge of half-edge h at its midpoint.
  void split(int h) {
    const int g = O_[h], hn = next(h), gn = next(g);
    const int a = C_[h], b = C_[hn], c = C_[prev(h)], d = C_[prev(g)];
    const int o1 = O_[hn], o2 = O_[gn];
    const int m = int(P_.size());
    P_.push_back(0.5 * (P_[a] + P_[b]));
    tri_.push_back(tri_[a]);
    s_.push_back(0.5 * (s_[a] + s_[b]));
    VH_.push_back(-1);
    deg_.push_back(4);
    const int k = int(C_.size());
    for (int v : {m, b, c, m, a, d}) C_.push_back(v);
    O_.resize(C_.size());
    C_[hn] = m;
    C_[gn] = m;
    // Faces now: (a, m, c), (m, b, c), (b, m, d), (m, a, d).
    link(h, k + 3);
    link(g, k);
    link(hn, k + 2);
    link(gn, k + 5);
    link(k + 1, o1);
    link(k + 4, o2);
    VH_[m] = k;
    VH_[a] = h;
    VH_[b] = g;
    ++deg_[c];
    ++deg_[d];
    ++alive_;
  }

  // The half-edge from a to b, or -1.
  int find_halfedge(int a, int b) const {
    int e = VH_[a];
    do {
      if (C_[next(e)] == b) return e;
      e = O_[prev(e)];
    } while (e != VH_[a]);
    return -1;
  }

  // Passes over the edges longer than 4/3 L at a pass's start, longest first (ties by the
  // vertices), each split once: splitting new halves at once would grow slivery fans.
  // Lengths are compared in steps of 2^-30 (4/3 L)^2: the two halves of a split edge are
  // equal but for their last bits, which differ with the input's scale, and the order of
  // their splits decides the connectivity (before, a mesh scaled by 0.001 was remeshed to
  // another vertex count: cow 2988 against 2990).
  void split_long() {
    const double quantum = std::ldexp(hi2_, -30);
    std::vector<std::pair<double, std::pair<int, int>>> todo;
    for (int pass = 0; pass < 30; ++pass) {
      todo.clear();
      for (int h = 0; h < int(C_.size()); ++h) {
        if (dead(h) || O_[h] < h) continue;
        const double l2 = (P_[C_[h]] - P_[C_[next(h)]]).squaredNorm();
        if (l2 > hi2_ * scale2(C_[h], C_[next(h)]))
          todo.push_back({-std::floor(l2 / quantum), {C_[h], C_[next(h)]}});
      }
      if (todo.empty()) break;
      std::sort(todo.begin(), todo.end());
      for (const auto& t : todo) {
        const int h = find_halfedge(t.second.first, t.second.second);
        if (h >= 0) split(h);
      }
    }
  }

  // Collapses the edge of h into its midpoint p, removing C[h], when that keeps the mesh a
  // closed manifold of the same topology, creates no edge over 4/3 L, and turns no face
  // by more than 60 degrees or makes it degenerate.
  bool try_collapse(int h) {
    if (alive_ <= 4) return false;
    const int g = O_[h], hn = next(h), hp = prev(h), gn = next(g), gp = prev(g);
    const int a = C_[h], b = C_[hn], c = C_[hp], d = C_[gp];
    const int f1 = h / 3, f2 = g / 3;
    const Vec3 p = 0.5 * (P_[a] + P_[b]);
    const double sp = std::min(s_[a], s_[b]);  // the merged vertex's scale
    // Link condition: a and b share exactly the neighbours c and d.
    ++epoch_;
    if (mark_.size() < P_.size()) mark_.resize(P_.size(), 0);
    int e = VH_[a];
    do {
      const int w = C_[next(e)];
      mark_[w] = epoch_;
      if ((P_[w] - p).squaredNorm() > hi2_ * sq(0.5 * (sp + s_[w])) && w != b) return false;
      e = O_[prev(e)];
    } while (e != VH_[a]);
    int common = 0;
    e = VH_[b];
    do {
      const int w = C_[next(e)];
      if (w != a && mark_[w] == epoch_) ++common;
      if ((P_[w] - p).squaredNorm() > hi2_ * sq(0.5 * (sp + s_[w])) && w != a) return false;
      e = O_[prev(e)];
    } while (e != VH_[b]);
    if (common != 2 || c == d) return false;
    // The midpoint stays near the input: an edge across a thin part (a finger's two sides)
    // is not collapsed into its inside.
    if (max_error2_ > 0) {
      Vec3 q;
      int face = -1;
      if (tree_.closest(p, q, face, nullptr, tri_[a], max_error2_ * sp * sp) >=
          max_error2_ * sp * sp)
        return false;
    }
    // Faces around a and b other than f1, f2 keep their orientation and shape.
    for (int x : {a, b}) {
      e = VH_[x];
      do {
        const int f = e / 3;
        if (f != f1 && f != f2) {
          const Vec3& q1 = P_[C_[next(e)]];
          const Vec3& q2 = P_[C_[prev(e)]];
          const Vec3 n0 = (q1 - P_[x]).cross(q2 - P_[x]);
          const Vec3 n1 = (q1 - p).cross(q2 - p);
          const double l0 = n0.norm(), l1 = n1.norm();
          // Not a needle: twice the area over the longest edge squared (about the
          // smallest angle in radians) stays above 0.05 (3 degrees).
          const double longest =
              std::max({(q1 - p).squaredNorm(), (q2 - p).squaredNorm(), (q2 - q1).squaredNorm()});
          if (!(l1 > 5e-2 * longest)) return false;
          if (n0.dot(n1) < 0.5 * l0 * l1) return false;
        }
        e = O_[prev(e)];
      } while (e != VH_[x]);
    }
    // Apply: a's corners become b's; f1 and f2 go.
    const int o1 = O_[hn], o2 = O_[hp], o3 = O_[gn], o4 = O_[gp];
    e = h;
    do {
      C_[e] = b;
      e = O_[prev(e)];
    } while (e != h);
    link(o1, o2);
    link(o3, o4);
    for (int f : {f1, f2})
      for (int k = 0; k < 3; ++k) {
        C_[3 * f + k] = -1;
        O_[3 * f + k] = -1;
      }
    VH_[a] = -1;
    VH_[b] = o2;
    VH_[c] = o1;
    VH_[d] = o3;
    deg_[b] += deg_[a] - 4;
    deg_[a] = 0;
    --deg_[c];
    --deg_[d];
    P_[b] = p;
    s_[b] = sp;
    --alive_;
    return true;
  }

  // Passes over the edges shorter than 4/5 L while a pass collapses more than 1% of the
  // vertices (a fine input takes several: each pass about halves it).
  void collapse_short() {
    for (int pass = 0; pass < 20; ++pass) {
      const int before = alive_;
      for (int h = 0; h < int(C_.size()); ++h) {
        if (dead(h) || O_[h] < h) continue;
        if ((P_[C_[h]] - P_[C_[next(h)]]).squaredNorm() < lo2_ * scale2(C_[h], C_[next(h)]))
          try_collapse(h);
      }
      if (before - alive_ <= before / 100) break;
    }
  }

  bool has_edge(int c, int d) const { return find_halfedge(c, d) >= 0; }

  // Flips the edge of h when that brings the four valences closer to 6 (sum of squared
  // deviations), the new diagonal is not an edge yet, and the two new faces are
  // no needles (as for collapses), within 60 degrees of each other and facing as the old
  // ones did.
  void flip_valences() {
    for (int h = 0; h < int(C_.size()); ++h) {
      if (dead(h) || O_[h] < h) continue;
      const int g = O_[h], hn = next(h), hp = prev(h), gn = next(g), gp = prev(g);
      const int a = C_[h], b = C_[hn], c = C_[hp], d = C_[gp];
      if (deg_[a] <= 3 || deg_[b] <= 3 || c == d) continue;
      auto sq = [](int x) { return x * x; };
      const int before = sq(deg_[a] - 6) + sq(deg_[b] - 6) + sq(deg_[c] - 6) + sq(deg_[d] - 6);
      const int after = sq(deg_[a] - 7) + sq(deg_[b] - 7) + sq(deg_[c] - 5) + sq(deg_[d] - 5);
      if (after >= before) continue;
      if (has_edge(c, d)) continue;
      const Vec3 &pa = P_[a], &pb = P_[b], &pc = P_[c], &pd = P_[d];
      const Vec3 old = (pb - pa).cross(pc - pa) + (pa - pb).cross(pd - pb);
      const Vec3 n1 = (pc - pd).cross(pa - pd), n2 = (pd - pc).cross(pb - pc);
      const double l1 = n1.norm(), l2 = n2.norm();
      const double diagonal = (pc - pd).squaredNorm();  // the new faces' shared edge
      if (!(l1 > 5e-2 * std::max({diagonal, (pa - pc).squaredNorm(), (pa - pd).squaredNorm()})) ||
          !(l2 > 5e-2 * std::max({diagonal, (pb - pc).squaredNorm(), (pb - pd).squaredNorm()})))
        continue;
      if (n1.dot(n2) < 0.5 * l1 * l2 || n1.dot(old) <= 0 || n2.dot(old) <= 0) continue;
      const int o_bc = O_[hn], o_ca = O_[hp], o_ad = O_[gn], o_db = O_[gp];
      C_[h] = d;
      C_[hn] = c;
      C_[hp] = a;
      C_[g] = c;
      C_[gn] = d;
      C_[gp] = b;
      link(h, g);
      link(hn, o_ca);
      link(hp, o_ad);
      link(gn, o_db);
      link(gp, o_bc);
      VH_[a] = hp;
      VH_[b] = gp;
      VH_[c] = hn;
      VH_[d] = gn;
      --deg_[a];
      --deg_[b];
      ++deg_[c];
      ++deg_[d];
    }
  }

  // Moves every vertex toward the area-weighted centroid of its neighbours within its
  // tangent plane, then onto the closest point of the input whose face agrees with its
  // normal (the plain closest point if none does within 2 L).
  void relax_and_project() {
    const int n = int(P_.size()), nf = int(C_.size() / 3);
    normal_.assign(n, Vec3::Zero());
    area_.assign(n, 0.0);
    for (int f = 0; f < nf; ++f) {
      const int a = C_[3 * f], b = C_[3 * f + 1], c = C_[3 * f + 2];
      const Vec3 nn = (P_[b] - P_[a]).cross(P_[c] - P_[a]);
      const double ar = nn.norm();
      for (int v : {a, b, c}) {
        normal_[v] += nn;
        area_[v] += ar;
      }
    }
    std::vector<Vec3> moved(n);
    for (int v = 0; v < n; ++v) {
      Vec3 sum = Vec3::Zero();
      double w = 0;
      int e = VH_[v];
      do {
        const int u = C_[next(e)];
        sum += area_[u] * P_[u];
        w += area_[u];
        e = O_[prev(e)];
      } while (e != VH_[v]);
      Vec3 nv = normal_[v];
      const double ln = nv.norm();
      if (!(w > 0) || !(ln > 0)) {
        moved[v] = P_[v];
        continue;
      }
      nv /= ln;
      normal_[v] = nv;
      const Vec3 t = sum / w - P_[v];
      moved[v] = P_[v] + t - nv * nv.dot(t);
    }
    const double reach2 = 4 * L_ * L_;
    for (int v = 0; v < n; ++v) {
      Vec3 q;
      int face = -1;
      tree_.closest(moved[v], q, face, &normal_[v], tri_[v], reach2);
      if (face < 0) tree_.closest(moved[v], q, face, nullptr, tri_[v]);
      if (face >= 0) {
        P_[v] = q;
        tri_[v] = face;
      } else {
        P_[v] = moved[v];
      }
    }
  }

  // Drops deleted vertices and faces, keeping the order of the rest.
  void compact() {
    const int n = int(P_.size()), nf = int(C_.size() / 3);
    std::vector<int> vnew(n, -1), fnew(nf, -1);
    int m = 0;
    for (int v = 0; v < n; ++v)
      if (VH_[v] >= 0) vnew[v] = m++;
    int mf = 0;
    for (int f = 0; f < nf; ++f)
      if (C_[3 * f] >= 0) fnew[f] = mf++;
    if (m == n && mf == nf) return;
    auto hnew = [&](int h) { return 3 * fnew[h / 3] + h % 3; };
    std::vector<Vec3> P(m);
    std::vector<int> VH(m), deg(m), tri(m);
    std::vector<double> sc(m);
    for (int v = 0; v < n; ++v)
      if (vnew[v] >= 0) {
        P[vnew[v]] = P_[v];
        VH[vnew[v]] = hnew(VH_[v]);
        deg[vnew[v]] = deg_[v];
        tri[vnew[v]] = tri_[v];
        sc[vnew[v]] = s_[v];
      }
    std::vector<int> C(3 * size_t(mf)), O(3 * size_t(mf));
    for (int f = 0; f < nf; ++f)
      if (fnew[f] >= 0)
        for (int k = 0; k < 3; ++k) {
          C[3 * fnew[f] + k] = vnew[C_[3 * f + k]];
          O[3 * fnew[f] + k] = hnew(O_[3 * f + k]);
        }
    P_.swap(P);
    VH_.swap(VH);
    deg_.swap(deg);
    tri_.swap(tri);
    s_.swap(sc);
    C_.swap(C);
    O_.swap(O);
  }

  const ClosestPointTree& tree_;
  std::vector<Vec3> P_;        // positions
  std::vector<int> C_, O_;     // corner -> vertex (-1: deleted face), opposite half-edge
  std::vector<int> VH_, deg_;  // an outgoing half-edge (-1: deleted vertex), valence
  std::vector<int> tri_;       // the input triangle each vertex was last projected to
  std::vector<double> s_;      // each vertex's target edge length over L (1 unless adaptive)
  std::vector<unsigned> mark_;
  std::vector<Vec3> normal_;
  std::vector<double> area_;
  unsigned epoch_ = 0;
  int alive_ = 0;
  double L_ = 0, hi2_ = 0, lo2_ = 0, max_error2_ = 0;
};

// Unit area-weighted vertex normals (zero where undefined).
std::vector<Vec3> vertex_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::vector<Vec3> N(V.rows(), Vec3::Zero());
  for (int f = 0; f < F.rows(); ++f) {
    const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Vec3 n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) N[F(f, k)] += n;
  }
  for (auto& n : N) {
    const double l = n.norm();
    n = l > 0 ? Vec3(n / l) : Vec3::Zero();
  }
  return N;
}

// For each row of V, the nearest row of RV whose normal agrees (within `reach`), else the
// plain nearest. A uniform grid of cell size `cell` over RV.
void nearest_agreeing(const Eigen::MatrixXd& V, const std::vector<Vec3>& N,
                      const Eigen::MatrixXd& RV, const std::vector<Vec3>& RN, double cell,
                      double reach, Eigen::VectorXi& map) {
  const PointGrid grid(RV, cell);
  map.resize(V.rows());
  for (int i = 0; i < V.rows(); ++i) {
    const Vec3 p = V.row(i).transpose();
    const int ok = grid.nearest(
        p, [&](int j) { return RN[j].dot(N[i]) > 0; }, reach);
    map[i] = ok >= 0 ? ok : grid.nearest(p, [](int) { return true; });
  }
}

// G: F with faces flipped so that each edge runs both ways (breadth first from the first
// face of each connected piece). Returns whether any face was flipped. Throws
// Error(open_mesh) for a boundary edge, Error(non_manifold) for an edge of more than two
// faces or a non-orientable surface.
bool orient_faces(int n, const Eigen::MatrixXi& F, Eigen::MatrixXi& G) {
  const int nf = int(F.rows());
  G = F;
  std::vector<int> start(n + 1, 0), faces(3 * size_t(nf));
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++start[F(f, k) + 1];
  for (int v = 0; v < n; ++v) start[v + 1] += start[v];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) faces[fill[F(f, k)]++] = f;
  }
  auto has = [&](int f, int v) { return G(f, 0) == v || G(f, 1) == v || G(f, 2) == v; };
  auto runs = [&](int f, int a, int b) {  // face f has the directed edge a -> b
    for (int k = 0; k < 3; ++k)
      if (G(f, k) == a && G(f, (k + 1) % 3) == b) return true;
    return false;
  };
  std::vector<char> seen(nf, 0);
  std::vector<int> queue;
  bool flipped = false;
  for (int seed = 0; seed < nf; ++seed) {
    if (seen[seed]) continue;
    seen[seed] = 1;
    queue.assign(1, seed);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int f = queue[q];
      for (int k = 0; k < 3; ++k) {
        const int a = G(f, k), b = G(f, (k + 1) % 3);
        int other = -1, count = 0;
        for (int i = start[a]; i < start[a + 1]; ++i) {
          const int g = faces[i];
          if (g != f && has(g, b)) {
            other = g;
            ++count;
          }
        }
        if (count == 0) throw Error(ErrorCode::open_mesh, "remesh: the mesh has boundary edges");
        if (count > 1)
          throw Error(ErrorCode::non_manifold, "remesh: an edge has more than two faces");
        if (!seen[other]) {
          seen[other] = 1;
          if (runs(other, a, b)) {
            std::swap(G(other, 1), G(other, 2));
            flipped = true;
          }
          queue.push_back(other);
        } else if (runs(other, a, b)) {
          throw Error(ErrorCode::non_manifold, "remesh: the surface is not orientable");
        }
      }
    }
  }
  return flipped;
}

}  // namespace

void remesh_isotropic(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::MatrixXd& RV,
                      Eigen::MatrixXi& RF, Eigen::VectorXi& map, const RemeshOptions& options,
                      const Progress& progress) {
  if (options.target_vertices < 4)
    throw Error(ErrorCode::invalid_options, "remesh: target_vertices must be at least 4");
  if (options.iterations < 1 || options.iterations > 100)
    throw Error(ErrorCode::invalid_options, "remesh: iterations must be in 1..100");
  if (!(options.adaptive >= 0) || !(options.min_scale > 0 && options.min_scale <= 1) ||
      !(options.max_error >= 0))
    throw Error(ErrorCode::invalid_options,
                "remesh: adaptive and max_error must be at least 0, min_scale in (0, 1]");
  if (F.rows() < 4 || V.rows() < 4)
    throw Error(ErrorCode::empty_mesh, "remesh: the mesh has fewer than 4 faces");
  if (!V.allFinite()) throw Error(ErrorCode::non_finite, "remesh: non-finite coordinates");
  for (int f = 0; f < F.rows(); ++f) {
    if ((F.row(f).array() < 0).any() || (F.row(f).array() >= V.rows()).any())
      throw Error(ErrorCode::malformed_file,
                  "remesh: face " + std::to_string(f) + " has a vertex index out of range");
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2))
      throw Error(ErrorCode::malformed_file,
                  "remesh: face " + std::to_string(f) + " repeats a vertex");
  }
  double area = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  if (!(area > 0)) throw Error(ErrorCode::empty_mesh, "remesh: the surface has no area");
  progress.report("remesh", 0.0);
  Eigen::MatrixXi G;
  const bool reoriented = orient_faces(int(V.rows()), F, G);
  if (reoriented && signed_volume(V, G) < 0) G.col(1).swap(G.col(2));
  const ClosestPointTree tree(V, G);
  Remesher r(V, G, tree);
  const double L = std::sqrt(2 * area / (std::sqrt(3.0) * options.target_vertices));
  r.set_length(L, options.max_error);
  double L_now = L;
  for (int it = 0; it < options.iterations; ++it) {
    if (options.adaptive > 0) r.update_scales(options.adaptive, options.min_scale);
    r.round();
    // The count comes out a few percent low (edges average slightly over L, thin parts
    // lose area): rescale L toward the target count, by at most 10% a round (a round on a
    // much finer input may not reach L yet), but not in the last two rounds.
    if (it + 2 < options.iterations) {
      L_now *= std::clamp(std::sqrt(double(r.vertices()) / options.target_vertices), 0.9, 1.1);
      r.set_length(L_now, options.max_error);
    }
    progress.report("remesh", double(it + 1) / (options.iterations + 1));
  }
  if (options.keep_volume) r.offset_for_volume(0.08 * L_now);
  r.output(RV, RF);
  nearest_agreeing(V, vertex_normals(V, G), RV, vertex_normals(RV, RF), L, 3 * L, map);
  progress.report("remesh", 1.0);
}

}  // namespace meshrig
