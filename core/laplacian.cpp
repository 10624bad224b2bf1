#include "core/laplacian.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace meshrig {

namespace {

// Builds a #V x #V matrix from per-face, per-corner half weights w(f, c) for the edge
// opposite corner c; weights of a row are replaced by uniform ones when unusable.
void assemble(int n, const Eigen::MatrixXi& F, const Eigen::MatrixXd& W, double min_row_weight,
              double min_edge_weight, Eigen::SparseMatrix<double>& L) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(F.rows() * 6 + n);
  for (int f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      int i = F(f, (c + 1) % 3), j = F(f, (c + 2) % 3);
      t.emplace_back(i, j, W(f, c));
      t.emplace_back(j, i, W(f, c));
    }
  }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, 0.0);
  L.resize(n, n);
  L.setFromTriplets(t.begin(), t.end());  // sums duplicates; keeps explicit zeros
  // Rows: diagonal = -sum of off-diagonals; fallback to uniform where needed.
  // L is column-major and symmetric in pattern, so column k holds row k's entries.
  for (int k = 0; k < L.outerSize(); ++k) {
    double sum = 0;
    bool finite = true;
    int deg = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it) {
      if (it.row() == k) continue;
      if (!std::isfinite(it.value()))
        finite = false;
      else if (it.value() < min_edge_weight)
        it.valueRef() = min_edge_weight;
      sum += it.value();
      ++deg;
    }
    bool uniform = !finite || !(sum > min_row_weight);
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it) {
      if (it.row() == k) continue;
      if (uniform) it.valueRef() = 1.0;
    }
    double diag = uniform ? -double(deg) : -sum;
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it)
      if (it.row() == k) it.valueRef() = diag;
  }
  // Column k now holds row k's weights (the uniform fallback may break symmetry, so
  // transpose to get rows right: entries were stored as column k = row k).
  L = Eigen::SparseMatrix<double>(L.transpose());
}

}  // namespace

void cotangent_laplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                         Eigen::SparseMatrix<double>& L, const LaplacianOptions& options) {
  Eigen::MatrixXd W(F.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d p[3] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                            V.row(F(f, 2)).transpose()};
    double area2 = (p[1] - p[0]).cross(p[2] - p[0]).norm();  // twice the area
    for (int c = 0; c < 3; ++c) {
      if (!(area2 * 0.5 >= options.min_face_area)) {
        W(f, c) = 0;
        continue;
      }
      Eigen::Vector3d a = p[(c + 1) % 3] - p[c], b = p[(c + 2) % 3] - p[c];
      double cot = a.dot(b) / area2;
      cot = std::clamp(cot, -options.max_abs_cot, options.max_abs_cot);
      W(f, c) = 0.5 * cot;
    }
  }
  assemble(int(V.rows()), F, W, options.min_row_weight, options.min_edge_weight, L);
}

namespace {

// Interior angle of a triangle with side lengths (opposite, adjacent, adjacent).
double corner_angle(double opposite, double l1, double l2) {
  return std::acos(
      std::clamp((l1 * l1 + l2 * l2 - opposite * opposite) / (2 * l1 * l2), -1.0, 1.0));
}

// An intrinsic triangulation: per face its corners' vertices, the length of the edge
// opposite each corner, and per half-edge (3 f + corner) the twin half-edge (-1: none).
struct Intrinsic {
  std::vector<std::array<int, 3>> v;
  std::vector<std::array<double, 3>> l;
  std::vector<int> twin;

  bool valid(int f) const {
    const auto& e = l[f];
    return e[0] + e[1] > e[2] && e[1] + e[2] > e[0] && e[2] + e[0] > e[1];
  }
  double angle(int h) const {
    int f = h / 3, c = h % 3;
    return corner_angle(l[f][c], l[f][(c + 1) % 3], l[f][(c + 2) % 3]);
  }
  bool delaunay(int h) const {
    int g = twin[h];
    if (g < 0 || !valid(h / 3) || !valid(g / 3)) return true;
    return angle(h) + angle(g) <= M_PI + 1e-10;
  }
  // Flips the edge opposite corner c of face f: faces (a, i, j), (b, j, i) become
  // (a, i, b), (b, j, a); the new edge's length comes from the quad laid out in the plane.
  void flip(int h) {
    const int g = twin[h], f = h / 3, c = h % 3, e = g / 3, d = g % 3;
    const int a = v[f][c], i = v[f][(c + 1) % 3], j = v[f][(c + 2) % 3], b = v[e][d];
    const double l_ij = l[f][c], l_ja = l[f][(c + 1) % 3], l_ai = l[f][(c + 2) % 3];
    const double l_ib = l[e][(d + 1) % 3], l_bj = l[e][(d + 2) % 3];
    const double ax = (l_ai * l_ai - l_ja * l_ja + l_ij * l_ij) / (2 * l_ij);
    const double ay = std::sqrt(std::max(0.0, l_ai * l_ai - ax * ax));
    const double bx = (l_ib * l_ib - l_bj * l_bj + l_ij * l_ij) / (2 * l_ij);
    const double by = -std::sqrt(std::max(0.0, l_ib * l_ib - bx * bx));
    const double l_ab = std::hypot(ax - bx, ay - by);
    const int t_ai = twin[3 * f + (c + 2) % 3], t_ja = twin[3 * f + (c + 1) % 3];
    const int t_bj = twin[3 * e + (d + 2) % 3], t_ib = twin[3 * e + (d + 1) % 3];
    v[f] = {a, i, b};
    l[f] = {l_ib, l_ab, l_ai};
    v[e] = {b, j, a};
    l[e] = {l_ja, l_ab, l_bj};
    link(3 * f, t_ib);
    link(3 * f + 2, t_ai);
    link(3 * e, t_ja);
    link(3 * e + 2, t_bj);
    link(3 * f + 1, 3 * e + 1);
  }
  void link(int x, int y) {
    twin[x] = y;
    if (y >= 0) twin[y] = x;
  }
};

}  // namespace

int intrinsic_delaunay_laplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                 Eigen::SparseMatrix<double>& L) {
  const int nf = int(F.rows()), n = int(V.rows());
  Intrinsic t;
  t.v.resize(nf);
  t.l.resize(nf);
  t.twin.assign(3 * nf, -1);
  // Twins: half-edges sorted by (from, to); the twin of (i, j) is (j, i).
  std::vector<std::array<int, 3>> keys;  // from, to, half-edge
  keys.reserve(3 * nf);
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      int i = F(f, (c + 1) % 3), j = F(f, (c + 2) % 3);
      t.v[f][c] = F(f, c);
      t.l[f][c] = (V.row(i) - V.row(j)).norm();
      keys.push_back({i, j, 3 * f + c});
    }
  std::sort(keys.begin(), keys.end());
  for (const auto& k : keys) {
    auto it = std::lower_bound(keys.begin(), keys.end(), std::array<int, 3>{k[1], k[0], -1});
    if (it != keys.end() && (*it)[0] == k[1] && (*it)[1] == k[0]) t.twin[k[2]] = (*it)[2];
  }
  // Flip until Delaunay: a FIFO of half-edges to check, the flipped quad's sides re-queued.
  std::vector<int> queue(3 * nf);
  std::vector<char> queued(3 * nf, 1);
  for (int h = 0; h < 3 * nf; ++h) queue[h] = h;
  int flips = 0;
  for (size_t q = 0; q < queue.size() && flips < 20 * nf; ++q) {
    const int h = queue[q];
    queued[h] = 0;
    if (t.delaunay(h)) continue;
    const int e = t.twin[h] / 3, f = h / 3;
    t.flip(h);
    ++flips;
    for (int x : {3 * f, 3 * f + 2, 3 * e, 3 * e + 2})
      if (!queued[x]) {
        queued[x] = 1;
        queue.push_back(x);
      }
  }
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(6 * nf + n);
  for (int f = 0; f < nf; ++f) {
    if (!t.valid(f)) continue;
    const auto& e = t.l[f];
    const double s = 0.5 * (e[0] + e[1] + e[2]);
    const double area = std::sqrt(std::max(0.0, s * (s - e[0]) * (s - e[1]) * (s - e[2])));
    if (!(area > 0)) continue;
    for (int c = 0; c < 3; ++c) {
      const double l1 = e[(c + 1) % 3], l2 = e[(c + 2) % 3];
      const double w = (l1 * l1 + l2 * l2 - e[c] * e[c]) / (8 * area);  // cot / 2
      if (!std::isfinite(w)) continue;
      const int i = t.v[f][(c + 1) % 3], j = t.v[f][(c + 2) % 3];
      trip.emplace_back(i, j, w);
      trip.emplace_back(j, i, w);
    }
  }
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, 0.0);
  L.resize(n, n);
  L.setFromTriplets(trip.begin(), trip.end());
  // An edge beside a degenerate face (its lengths no longer a triangle, as on a contracted
  // mesh) lacks that face's half and can stay negative: clamped to 0. Then rows sum to 0.
  for (int k = 0; k < L.outerSize(); ++k) {
    double sum = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it)
      if (it.row() != k) {
        if (it.value() < 0) it.valueRef() = 0;
        sum += it.value();
      }
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it)
      if (it.row() == k) it.valueRef() = -sum;
  }
  return flips;
}

void uniform_laplacian(int num_vertices, const Eigen::MatrixXi& F, Eigen::SparseMatrix<double>& L) {
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(F.rows(), 3);
  assemble(num_vertices, F, W, 1.0, 0.0, L);  // every row falls back to uniform
}

}  // namespace meshrig
