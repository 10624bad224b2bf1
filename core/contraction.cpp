#include "core/contraction.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/laplacian.h"

namespace meshrig {

Eigen::VectorXd one_ring_areas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::VectorXd A = Eigen::VectorXd::Zero(V.rows());
  for (int f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    double area = 0.5 * (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) A[F(f, k)] += area;
  }
  return A;
}

double signed_volume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  double vol = 0;
  for (int f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    vol += a.dot(b.cross(c));
  }
  return vol / 6.0;
}

void contract(const Eigen::MatrixXd& V_in, const Eigen::MatrixXi& F, Eigen::MatrixXd& C,
              const ContractionOptions& opt, const Progress& progress, ContractionStats* stats) {
  const int n = int(V_in.rows());
  ContractionStats st;
  // Normalize: centre of the bounding box at the origin, unit diagonal.
  Eigen::RowVector3d lo = V_in.colwise().minCoeff(), hi = V_in.colwise().maxCoeff();
  Eigen::RowVector3d centre = 0.5 * (lo + hi);
  double diag = (hi - lo).norm();
  if (!(diag > 0) || !std::isfinite(diag))
    throw Error(ErrorCode::internal, "contraction: empty extent");
  Eigen::MatrixXd V = (V_in.rowwise() - centre) / diag;

  const Eigen::VectorXd A0 = one_ring_areas(V, F);
  double area0 = A0.sum() / 3.0;
  double vol0 = std::abs(signed_volume(V, F));
  double mean_face_area = area0 / std::max<Eigen::Index>(1, F.rows());
  double wl = opt.wl0_scale / std::sqrt(std::max(mean_face_area, 1e-300));
  const double wl_cap = wl * opt.wl_max;
  Eigen::VectorXd wh = Eigen::VectorXd::Constant(n, opt.wh0);

  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  bool analyzed = false;
  Eigen::Index analyzed_nnz = -1;
  Eigen::MatrixXd cur = V;
  double prev_area = area0;
  Eigen::SparseMatrix<double> L, LtL, H(n, n);
  for (int it = 0; it < opt.max_iterations; ++it) {
    progress.report("contraction", double(it) / opt.max_iterations);
    bool new_pattern = false;
    if (opt.laplacian == ContractionLaplacian::intrinsic_delaunay) {
      intrinsic_delaunay_laplacian(cur, F, L);
      new_pattern = true;  // flips change it
    } else if (it == 0 || opt.laplacian == ContractionLaplacian::cotangent) {
      cotangent_laplacian(cur, F, L);
    }
    if (it == 0 || opt.laplacian != ContractionLaplacian::fixed) {  // a fixed L: L^T L once
      Eigen::SparseMatrix<double> Lt = L.transpose();
      LtL = Lt * L;
    }
    Eigen::SparseMatrix<double> A = (wl * wl) * LtL;
    std::vector<Eigen::Triplet<double>> diag_t;
    diag_t.reserve(n);
    for (int i = 0; i < n; ++i) diag_t.emplace_back(i, i, wh[i] * wh[i]);
    H.setFromTriplets(diag_t.begin(), diag_t.end());
    A += H;
    A.makeCompressed();
    if (!analyzed || new_pattern || A.nonZeros() != analyzed_nnz) {
      solver.analyzePattern(A);  // once, unless intrinsic flips change the pattern
      analyzed = true;
      analyzed_nnz = A.nonZeros();
    }
    solver.factorize(A);
    if (solver.info() != Eigen::Success) {
      if (it == 0) throw Error(ErrorCode::internal, "contraction: factorization failed");
      break;
    }
    Eigen::MatrixXd rhs = wh.array().square().matrix().asDiagonal() * cur;
    Eigen::MatrixXd next = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !next.allFinite()) {
      if (it == 0) throw Error(ErrorCode::internal, "contraction: solve failed");
      break;
    }
    Eigen::VectorXd At = one_ring_areas(next, F);
    double area = At.sum() / 3.0;
    if (area > prev_area && it > 0) {
      st.reverted = true;
      break;
    }  // degrading: keep last good
    cur = next;
    prev_area = area;
    ++st.iterations;
    st.area_ratio = area / area0;
    st.volume_ratio = vol0 > 0 ? std::abs(signed_volume(cur, F)) / vol0 : 0.0;
    if (st.area_ratio < opt.stop_area_ratio || st.volume_ratio < opt.stop_volume_ratio) break;
    wl = std::min(wl * opt.sl, wl_cap);
    for (int i = 0; i < n; ++i) {
      double r = At[i] > 0 ? std::sqrt(A0[i] / At[i]) : opt.wh_max;
      wh[i] = std::min(opt.wh0 * r, opt.wh_max);
    }
  }
  progress.report("contraction", 1.0);
  C = (cur * diag).rowwise() + centre;
  if (stats) *stats = st;
}

}  // namespace meshrig
