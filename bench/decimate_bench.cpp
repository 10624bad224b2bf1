// Times decimate() alone on the pipeline's normalized copy of MESH (best of N runs, CPU and
// wall seconds) and prints a hash of the output (DV, DF, map) so that a change can be checked
// to give byte-identical proxies, and the proxy's quality: its RMS plane distance (the
// input faces' planes, area-weighted, at the proxy vertices their corners went to, in units
// of the bounding-box diagonal) and its volume over the input's.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <Eigen/Geometry>

#include "bench/bench_util.h"
#include "core/contraction.h"  // signed_volume
#include "core/decimate.h"
#include "core/error.h"
#include "core/intake.h"

using namespace meshrig;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double rms_plane_distance(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                          const Eigen::MatrixXd& DV, const Eigen::VectorXi& map) {
  double err = 0, area = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    Eigen::Vector3d n = (b - a).cross(c - a);
    double l = n.norm();
    if (!(l > 0)) continue;
    n /= l;
    for (int k = 0; k < 3; ++k) {
      double d = (Eigen::Vector3d(DV.row(map[F(f, k)])) - a).dot(n);
      err += l * d * d;
    }
    area += 3 * l;
  }
  return std::sqrt(err / std::max(area, 1e-300));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    return 2;
  }
  int runs = 1;
  DecimateOptions opt;
  for (int i = 2; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--runs")
      runs = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--target")
      opt.target_vertices = std::atoi(argv[i + 1]);
    else if (a == "--split-keep")
      opt.split_keep = std::atoi(argv[i + 1]);
    else if (a == "--split-above")
      opt.split_above = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    Mesh mesh = read_mesh_file(argv[1]);
    // The same normalization as rig_mesh: bounding-box centre at the origin, unit diagonal.
    Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
    Eigen::MatrixXd V = (mesh.V.rowwise() - 0.5 * (lo + hi)) / (hi - lo).norm();
    double best_cpu = 1e300, best_wall = 1e300;
    uint64_t h = 0;
    Eigen::Index nv = 0;
    double rms = 0, vol = 0;
    for (int r = 0; r < runs; ++r) {
      Eigen::MatrixXd DV;
      Eigen::MatrixXi DF;
      Eigen::VectorXi map;
      double c0 = cpu_seconds();
      auto t0 = std::chrono::steady_clock::now();
      decimate(V, mesh.F, DV, DF, map, opt);
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      double cpu = cpu_seconds() - c0;
      best_cpu = std::min(best_cpu, cpu);
      best_wall = std::min(best_wall, wall);
      h = 14695981039346656037ull;
      h = bench::fnv(h, DV.data(), sizeof(double) * DV.size());
      h = bench::fnv(h, DF.data(), sizeof(int) * DF.size());
      h = bench::fnv(h, map.data(), sizeof(int) * map.size());
      nv = DV.rows();
      rms = rms_plane_distance(V, mesh.F, DV, map);
      vol = signed_volume(DV, DF) / signed_volume(V, mesh.F);
    }
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    std::printf(
        "vertices %ld -> %ld  cpu %.3f s  wall %.3f s  peak %.0f MB  hash %016llx  "
        "rms plane distance %.3e  volume ratio %.4f\n",
        long(mesh.V.rows()), long(nv), best_cpu, best_wall, u.ru_maxrss / 1024.0,
        (unsigned long long)h, rms, vol);
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
