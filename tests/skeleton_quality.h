// The skeleton quality rules of issue 3, shared by the tests and the benchmark (no GoogleTest
// here; the assertions are in tests/skeleton_expect.h): leaves, the named extremities a
// rigger expects (points taken from the mesh), and the checks of a skeleton against them and
// against the mesh's inside.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/fill_holes.h"
#include "core/mesh.h"
#include "core/skeleton.h"
#include "core/subdivide.h"
#include "core/winding_number.h"

namespace meshrig::quality {

inline double diagonal(const Eigen::MatrixXd& V) {
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

inline std::vector<int> leaves(const Skeleton& s) {
  std::vector<int> nchild(s.joints.size(), 0);
  for (const auto& j : s.joints)
    if (j.parent >= 0) ++nchild[j.parent];
  std::vector<int> out;
  for (size_t j = 0; j < s.joints.size(); ++j)
    if (nchild[j] == 0) out.push_back(int(j));
  return out;
}

// The mesh as the quality rules take it (quality_bench and the tests): mannequin-devil, the
// one closed mesh read with a hole (64 edges at its neck), with that hole filled.
inline Mesh closed(const std::string& name, Mesh m) {
  if (name == "mannequin-devil.off") fill_holes(m, FillHolesOptions{});
  return m;
}

// The mesh after `levels` Loop subdivisions, as if read from a file (no welding needed).
inline Mesh subdivided(const Mesh& m, int levels) {
  Mesh sub;
  loop_subdivide(m.V, m.F, SubdivideOptions{levels}, sub.V, sub.F);
  sub.input_V = sub.V;
  sub.input_F = sub.F;
  sub.input_to_welded = Eigen::VectorXi::LinSpaced(sub.V.rows(), 0, int(sub.V.rows()) - 1);
  return sub;
}

// Moves every coordinate of V by a deterministic pseudo-random offset in
// [-amplitude/2, amplitude/2] (the same sequence on every call).
inline void jitter(Eigen::MatrixXd& V, double amplitude) {
  std::uint32_t x = 12345;
  for (Eigen::Index i = 0; i < V.size(); ++i) {
    x = x * 1103515245u + 12345u;
    V.data()[i] += amplitude * (((x >> 8) & 0xffff) / 65535.0 - 0.5);
  }
}

// Joint positions: all, or only the joints listed in `only`.
inline std::vector<Eigen::Vector3d> positions(const Skeleton& s,
                                              const std::vector<int>* only = nullptr) {
  std::vector<Eigen::Vector3d> out;
  if (only)
    for (int j : *only) out.push_back(s.joints[j].position);
  else
    for (const auto& j : s.joints) out.push_back(j.position);
  return out;
}

// Symmetric Hausdorff distance between two point sets (0 when both are empty).
inline double hausdorff(const std::vector<Eigen::Vector3d>& a,
                        const std::vector<Eigen::Vector3d>& b) {
  auto one_sided = [](const std::vector<Eigen::Vector3d>& x,
                      const std::vector<Eigen::Vector3d>& y) {
    double worst = 0;
    for (const auto& p : x) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& q : y) best = std::min(best, (p - q).norm());
      worst = std::max(worst, best);
    }
    return worst;
  };
  return std::max(one_sided(a, b), one_sided(b, a));
}

// Extremities a rigger expects, as points taken from the mesh by rules written here
// (checked on renders; never chosen by looking at the skeleton).
//
// A limb's end is its cap: the area centroid of the mesh within 0.05 diagonals of the
// limb's tip vertex (a single vertex of a broad end, e.g. a heel on a flat sole, is
// arbitrary; the cap is not). Tips are local maxima of the geodesic distance (along mesh
// edges) from the centre vertex (the one nearest the vertex centroid): a vertex is a
// maximum if no vertex within 0.1 diagonals is farther. They are named by position.
struct Extremity {
  std::string name;
  Eigen::Vector3d point;
};

// Geodesic distance along edges from vertex src (Dijkstra).
inline Eigen::VectorXd edge_geodesic(const Mesh& m, const std::vector<int>& src) {
  std::vector<std::vector<std::pair<int, double>>> adj(m.V.rows());
  for (int f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      double w = (m.V.row(a) - m.V.row(b)).norm();
      adj[a].push_back({b, w});
      adj[b].push_back({a, w});
    }
  Eigen::VectorXd D = Eigen::VectorXd::Constant(m.V.rows(), 1e300);
  std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>>
      q;
  for (int s : src) D[s] = 0, q.push({0.0, s});
  while (!q.empty()) {
    auto [d, u] = q.top();
    q.pop();
    if (d > D[u]) continue;
    for (auto [v, w] : adj[u])
      if (d + w < D[v]) D[v] = d + w, q.push({d + w, v});
  }
  return D;
}

// Vertices whose D is the largest within radius r (ties: the lower index wins), by D
// descending.
inline std::vector<int> local_maxima(const Mesh& m, const Eigen::VectorXd& D, double r) {
  std::map<std::array<int, 3>, std::vector<int>> grid;
  auto cell = [&](int i) {
    return std::array<int, 3>{int(std::floor(m.V(i, 0) / r)), int(std::floor(m.V(i, 1) / r)),
                              int(std::floor(m.V(i, 2) / r))};
  };
  for (int i = 0; i < m.V.rows(); ++i) grid[cell(i)].push_back(i);
  std::vector<int> out;
  for (int i = 0; i < m.V.rows(); ++i) {
    auto c = cell(i);
    bool best = true;
    for (int dx = -1; dx <= 1 && best; ++dx)
      for (int dy = -1; dy <= 1 && best; ++dy)
        for (int dz = -1; dz <= 1 && best; ++dz) {
          auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (j != i && (m.V.row(i) - m.V.row(j)).norm() < r &&
                (D[j] > D[i] || (D[j] == D[i] && j < i))) {
              best = false;
              break;
            }
        }
    if (best) out.push_back(i);
  }
  std::sort(out.begin(), out.end(), [&](int a, int b) { return D[a] > D[b]; });
  return out;
}

// Tips of the limbs: the local maxima of the geodesic distance from the centre vertex.
inline std::vector<int> geodesic_tips(const Mesh& m, double radius_in_diagonals = 0.1) {
  Eigen::RowVector3d c = m.V.colwise().mean();
  int centre = 0;
  (m.V.rowwise() - c).rowwise().squaredNorm().minCoeff(&centre);
  return local_maxima(m, edge_geodesic(m, {centre}), radius_in_diagonals * diagonal(m.V));
}

// Vertex areas: a third of the incident faces' areas.
inline Eigen::VectorXd vertex_areas(const Mesh& m) {
  Eigen::VectorXd area = Eigen::VectorXd::Zero(m.V.rows());
  for (int f = 0; f < m.F.rows(); ++f) {
    Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    double A = (b - a).cross(c - a).norm() / 6;
    for (int k = 0; k < 3; ++k) area[m.F(f, k)] += A;
  }
  return area;
}

// Area centroid of the vertices passing keep.
template <class Keep>
inline Eigen::Vector3d area_centroid(const Mesh& m, Keep keep) {
  const Eigen::VectorXd area = vertex_areas(m);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0;
  for (int i = 0; i < m.V.rows(); ++i)
    if (keep(i)) sum += area[i] * m.V.row(i).transpose(), total += area[i];
  return sum / total;
}

// The cap of the limb ending at vertex tip: the area centroid of the vertices within
// 0.05 diagonals of it.
inline Eigen::Vector3d cap(const Mesh& m, int tip) {
  const double r = 0.05 * diagonal(m.V);
  return area_centroid(m, [&](int i) { return (m.V.row(i) - m.V.row(tip)).norm() <= r; });
}

// The sole of a foot standing on the ground (axis up): the area centroid of the vertices
// passing side whose height is within 0.01 diagonals of the lowest of them (a flat sole
// has no single lowest vertex).
template <class Side>
inline Eigen::Vector3d sole(const Mesh& m, int up, Side side) {
  double low = 1e300;
  for (int i = 0; i < m.V.rows(); ++i)
    if (side(m.V.row(i))) low = std::min(low, m.V(i, up));
  const double band = 0.01 * diagonal(m.V);
  return area_centroid(m, [&](int i) { return side(m.V.row(i)) && m.V(i, up) <= low + band; });
}

// The vertex maximizing a score among those passing a filter.
template <class Score, class Keep>
inline int argmax(const Mesh& m, Score score, Keep keep) {
  int best = -1;
  for (int i = 0; i < m.V.rows(); ++i)
    if (keep(m.V.row(i)) && (best < 0 || score(m.V.row(i)) > score(m.V.row(best)))) best = i;
  return best;
}

// Sorts tips by a coordinate (ascending).
inline std::vector<int> by(const Mesh& m, std::vector<int> tips, int axis) {
  std::sort(tips.begin(), tips.end(), [&](int a, int b) { return m.V(a, axis) < m.V(b, axis); });
  return tips;
}

// Sides: "left" is the -x side (as seen from the front) for man, homer and camel;
// the elephant faces +x, so its sides are named by z.
inline std::vector<Extremity> named_extremities(const std::string& name, const Mesh& m) {
  std::vector<Extremity> out;
  auto add = [&](const std::string& n, int tip) { out.push_back({n, cap(m, tip)}); };
  const std::vector<int> tips = geodesic_tips(m);
  if (name == "man.off" || name == "homer.off") {
    // Humanoids (man z-up, homer y-up), standing: head = the highest tip; feet = the
    // soles on each side of x; hands = the tips other than the head and the two lowest
    // (the feet) farthest out in x on each side (man's right arm is bent forward: its
    // max-x point is the elbow, its geodesic tip is the hand; homer's fourth tip is his
    // seat).
    const int up = name == "man.off" ? 2 : 1;
    std::vector<int> t = by(m, tips, up);
    add("head", t.back());
    out.push_back(
        {"left foot", sole(m, up, [](const Eigen::RowVector3d& p) { return p.x() < 0; })});
    out.push_back(
        {"right foot", sole(m, up, [](const Eigen::RowVector3d& p) { return p.x() > 0; })});
    std::vector<int> rest = by(m, std::vector<int>(t.begin() + 2, t.end() - 1), 0);
    add("left hand", rest.front());
    add("right hand", rest.back());
  } else if (name == "camel.off") {
    // y-up, head at +z, standing: feet = the soles in each (side of x, half of z);
    // head = the highest tip; tail = the rearmost (min z) tip other than the four lowest
    // (the feet). (The min z vertex is no tail: it is the hock of the left hind leg.)
    for (int front = 0; front < 2; ++front)
      for (int right = 0; right < 2; ++right)
        out.push_back(
            {std::string(front ? "front " : "hind ") + (right ? "right" : "left") + " foot",
             sole(m, 1, [&](const Eigen::RowVector3d& p) {
               return (p.z() > 0) == bool(front) && (p.x() > 0) == bool(right);
             })});
    const std::vector<int> t = by(m, tips, 1);
    add("head", t.back());
    add("tail", by(m, std::vector<int>(t.begin() + 4, t.end()), 2).front());
  } else if (name == "hand.off") {
    // A fist, wrist cap at min z. Thumb tip = the lowest-y (palm side) tip of the geodesic
    // distance from the wrist cap (the vertices within 0.01 diagonals of min z). The four
    // fingertips are not named: they are tucked against the palm, where no rule tried
    // finds them (the geodesic maxima from the wrist land on the curled knuckles, two on
    // one finger and none on the little finger).
    const double low = m.V.col(2).minCoeff(), band = 0.01 * diagonal(m.V);
    std::vector<int> wrist;
    for (int i = 0; i < m.V.rows(); ++i)
      if (m.V(i, 2) <= low + band) wrist.push_back(i);
    std::vector<int> t = local_maxima(m, edge_geodesic(m, wrist), 0.1 * diagonal(m.V));
    add("thumb tip", by(m, t, 1).front());
  } else if (name == "elephant.off") {
    // y-up, rearing on its hind legs, head at +x (two feet are off the ground, so feet are
    // tips, not soles): feet = the four lowest tips, hind = the two of lower x, each pair
    // split by z; trunk = the highest tip; tail = the rearmost (min x) vertex above the
    // raised hind foot (y > -0.35; that foot's tip is at y = -0.43).
    std::vector<int> t = by(m, tips, 1);
    std::vector<int> feet = by(m, std::vector<int>(t.begin(), t.begin() + 4), 0);
    for (int pair = 0; pair < 2; ++pair) {
      std::vector<int> two = by(m, {feet[2 * pair], feet[2 * pair + 1]}, 2);
      add(std::string(pair ? "front" : "hind") + " -z foot", two[0]);
      add(std::string(pair ? "front" : "hind") + " +z foot", two[1]);
    }
    add("trunk", t.back());
    add("tail", argmax(
                    m, [](const Eigen::RowVector3d& p) { return -p.x(); },
                    [](const Eigen::RowVector3d& p) { return p.y() > -0.35; }));
  } else if (name == "mannequin-devil.off") {
    // A head-and-neck bust (devil horns), not a whole figure: it has no hands or feet.
    // z-up: the neck is cut off at min z (its one hole, closed by hole filling) and the
    // crown is the max-z vertex, on the mid plane x = 0; the face looks towards -y.
    // head = the crown's cap.
    add("head",
        argmax(
            m, [](const Eigen::RowVector3d& p) { return p.z(); }, [](auto&&) { return true; }));
  }
  return out;
}

// A skeleton against named extremities: the nearest leaf of each (in mesh units) and the
// leaves farther than 0.05 diagonals from every named point.
struct ExtremityCheck {
  std::vector<Extremity> named;
  std::vector<double> nearest_leaf;  // per named
  std::vector<int> beyond;           // joint indices of the unmatched leaves
  size_t leaves = 0;
  double diagonal = 0;
  // Named extremities with a leaf within 0.05 diagonals.
  size_t found() const {
    size_t n = 0;
    for (double d : nearest_leaf) n += d < 0.05 * diagonal;
    return n;
  }
  // The rule of issue 3: every named extremity found, at most 3 leaves beyond them.
  bool passes() const { return found() == named.size() && leaves <= named.size() + 3; }
};

inline ExtremityCheck check_extremities(const std::vector<Extremity>& named, const Skeleton& s,
                                        double diag) {
  ExtremityCheck c;
  c.named = named;
  c.diagonal = diag;
  const std::vector<int> lv = leaves(s);
  c.leaves = lv.size();
  for (const auto& e : named) {
    double best = 1e300;
    for (int j : lv) best = std::min(best, (s.joints[j].position - e.point).norm());
    c.nearest_leaf.push_back(best);
  }
  for (int j : lv) {
    double best = 1e300;
    for (const auto& e : named) best = std::min(best, (s.joints[j].position - e.point).norm());
    if (best > 0.05 * diag) c.beyond.push_back(j);
  }
  return c;
}

// Joints and points sampled along the bones (19 per bone) with |winding number| <= 0.5.
struct InsideCheck {
  int joints = 0, outside_joints = 0, samples = 0, outside_samples = 0;
  // The rule of issue 3: every joint inside, at least 98% of the samples.
  bool passes() const { return outside_joints == 0 && outside_samples <= 0.02 * samples; }
};

inline InsideCheck check_inside(const WindingNumber& wn, const Skeleton& s) {
  InsideCheck c;
  c.joints = int(s.joints.size());
  for (const auto& j : s.joints) c.outside_joints += std::abs(wn(j.position)) <= 0.5;
  for (size_t j = 1; j < s.joints.size(); ++j) {
    const Eigen::Vector3d a = s.joints[s.joints[j].parent].position, b = s.joints[j].position;
    for (int k = 1; k < 20; ++k) {
      ++c.samples;
      Eigen::Vector3d q = a + (b - a) * (k / 20.0);
      c.outside_samples += std::abs(wn(q)) <= 0.5;
    }
  }
  return c;
}

}  // namespace meshrig::quality
