// Times remesh_isotropic() on the pipeline's normalized copy of MESH (best of N runs, wall
// and CPU seconds), optionally after Loop subdivision, and prints the result's quality: vertex
// count, edge lengths over the target L, smallest angles, two-sided distance to the input
// (in diagonals), volume over the input's, valence-6 share, and a hash of (RV, RF, map).
// Usage: remesh_bench MESH [target=3000] [runs=3] [loop_levels=0] [iterations=default]
//                     [adaptive=0]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "bench/bench_util.h"
#include "core/closest_point.h"
#include "core/contraction.h"  // signed_volume
#include "core/intake.h"
#include "core/remesh.h"
#include "core/subdivide.h"

using namespace meshrig;

namespace {

double area(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  double s = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    s += 0.5 * (b - a).cross(c - a).norm();
  }
  return s;
}

// Max and 99th percentile of the distance from the rows of P to the surface (V, F).
void distances(const Eigen::MatrixXd& P, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
               double& max, double& p99) {
  ClosestPointTree tree(V, F);
  std::vector<double> d(P.rows());
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    Eigen::Vector3d q;
    int f;
    d[i] = std::sqrt(tree.closest(P.row(i).transpose(), q, f));
  }
  std::sort(d.begin(), d.end());
  max = d.back();
  p99 = d[size_t(0.99 * (d.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr, "usage: remesh_bench MESH [target] [runs] [loop_levels] [iterations] [adaptive]\n");
    return 2;
  }
  Mesh m = read_mesh_file(argv[1]);
  RemeshOptions o;
  if (argc > 2) o.target_vertices = std::atoi(argv[2]);
  const int runs = argc > 3 ? std::atoi(argv[3]) : 3;
  const int levels = argc > 4 ? std::atoi(argv[4]) : 0;
  if (argc > 5) o.iterations = std::atoi(argv[5]);
  if (argc > 6) o.adaptive = std::atof(argv[6]);
  if (argc > 7) o.max_error = std::atof(argv[7]);
  Eigen::MatrixXd V = m.V;
  Eigen::MatrixXi F = m.F;
  if (levels > 0) loop_subdivide(m.V, m.F, SubdivideOptions{levels}, V, F);
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  V = (V.rowwise() - 0.5 * (lo + hi)) / (hi - lo).norm();

  Eigen::MatrixXd RV;
  Eigen::MatrixXi RF;
  Eigen::VectorXi map;
  double best = HUGE_VAL, best_cpu = HUGE_VAL;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    remesh_isotropic(V, F, RV, RF, map, o);
    best_cpu = std::min(best_cpu, double(std::clock() - c0) / CLOCKS_PER_SEC);
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double L = std::sqrt(2 * area(V, F) / (std::sqrt(3.0) * o.target_vertices));
  std::vector<double> len;
  std::vector<int> val(RV.rows(), 0);
  double min_angle = 180;
  int below[3] = {0, 0, 0};  // faces with a min angle below 5, 10, 20 degrees
  for (Eigen::Index f = 0; f < RF.rows(); ++f) {
    double fmin = 180;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = RV.row(RF(f, k)), b = RV.row(RF(f, (k + 1) % 3)),
                            c = RV.row(RF(f, (k + 2) % 3));
      if (RF(f, k) < RF(f, (k + 1) % 3)) len.push_back((b - a).norm() / L);
      ++val[RF(f, k)];
      const double cosv = (b - a).normalized().dot((c - a).normalized());
      fmin = std::min(fmin, std::acos(std::clamp(cosv, -1.0, 1.0)) * 180 / M_PI);
    }
    min_angle = std::min(min_angle, fmin);
    below[0] += fmin < 5;
    below[1] += fmin < 10;
    below[2] += fmin < 20;
  }
  std::sort(len.begin(), len.end());
  size_t in_band = 0;
  for (double l : len) in_band += l >= 0.6 && l <= 1.4;
  int six = 0;
  for (int v : val) six += v == 6;
  double out_max, out_p99, in_max, in_p99;
  distances(RV, V, F, out_max, out_p99);
  distances(V, RV, RF, in_max, in_p99);
  double map_max = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    map_max = std::max(map_max, (V.row(i) - RV.row(map[i])).norm() / L);
  uint64_t h = 1469598103934665603ull;
  h = bench::fnv(h, RV.data(), sizeof(double) * RV.size());
  h = bench::fnv(h, RF.data(), sizeof(int) * RF.size());
  h = bench::fnv(h, map.data(), sizeof(int) * map.size());
  std::printf("%s levels=%d: %ld v -> %ld v (target %d, %d iterations) in %.4f s (CPU %.4f s)\n",
              argv[1], levels, long(V.rows()), long(RV.rows()), o.target_vertices, o.iterations,
              best, best_cpu);
  std::printf("  edges/L: min %.3f p1 %.3f median %.3f p99 %.3f max %.3f; in [0.6,1.4]: %.2f%%\n",
              len.front(), len[len.size() / 100], len[len.size() / 2], len[len.size() * 99 / 100],
              len.back(), 100.0 * in_band / len.size());
  std::printf("  min angle %.2f deg; faces below 5/10/20 deg: %d/%d/%d of %ld; valence 6: %.1f%%\n",
              min_angle, below[0], below[1], below[2], long(RF.rows()), 100.0 * six / RV.rows());
  std::printf("  output->input max %.5f p99 %.5f; input->output max %.5f p99 %.5f (diagonals)\n",
              out_max, out_p99, in_max, in_p99);
  std::printf("  volume ratio %.5f; map max %.3f L; hash %016llx\n",
              signed_volume(RV, RF) / signed_volume(V, F), map_max, (unsigned long long)h);
  return 0;
}
