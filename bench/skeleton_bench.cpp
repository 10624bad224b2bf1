// skeleton_bench MESH [--runs N] [--subdivide L] [--detail X] [--proxy N]
//                [--extraction stable|qem] [--json OUT]
// Prints the wall time of reading the mesh, of every skeleton stage and of writing the
// skeleton JSON (best of N runs), the joint count and the peak memory (getrusage).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

#include "core/error.h"
#include "core/exports.h"
#include "core/intake.h"
#include "core/pipeline.h"
#include "core/subdivide.h"

using namespace meshrig;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: skeleton_bench MESH [--runs N] [--subdivide L] [--detail X] [--proxy N] "
                 "[--extraction stable|qem] [--json OUT]\n");
    return 2;
  }
  std::string path = argv[1], json_out, extraction = "stable";
  int runs = 3, levels = 0;
  RigOptions opt;
  opt.compute_weights = false;
  for (int i = 2; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--subdivide") levels = std::atoi(argv[i + 1]);
    else if (a == "--detail") opt.detail = std::atof(argv[i + 1]);
    else if (a == "--proxy") opt.proxy_vertices = std::atoi(argv[i + 1]);
    else if (a == "--json") json_out = argv[i + 1];
    else if (a == "--extraction") extraction = argv[i + 1];
    else { std::fprintf(stderr, "unknown option %s\n", a.c_str()); return 2; }
  }
  try {
    set_extraction(opt, extraction);
    using clock = std::chrono::steady_clock;
    double best_total = 1e300, best_read = 0, best_write = 0;
    RigResult best;
    std::string json;
    size_t nv = 0;
    for (int r = 0; r < runs; ++r) {
      auto t0 = clock::now();
      Mesh mesh = read_mesh_file(path);
      if (levels > 0) {
        Mesh sub;
        loop_subdivide(mesh.V, mesh.F, SubdivideOptions{levels}, sub.V, sub.F);
        sub.input_V = sub.V;
        sub.input_F = sub.F;
        sub.input_to_welded = Eigen::VectorXi::LinSpaced(sub.V.rows(), 0, int(sub.V.rows()) - 1);
        mesh = sub;
      }
      auto t1 = clock::now();
      RigResult res = rig_mesh(mesh, opt);
      auto t2 = clock::now();
      json = write_skeleton_json(mesh, res.skeleton, nullptr);
      auto t3 = clock::now();
      double total = std::chrono::duration<double>(t3 - t0).count();
      nv = mesh.input_V.rows();
      if (total < best_total) {
        best_total = total;
        best_read = std::chrono::duration<double>(t1 - t0).count();
        best_write = std::chrono::duration<double>(t3 - t2).count();
        best = res;
      }
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    std::printf("mesh %s  vertices %zu  joints %zu  (best of %d runs)\n", path.c_str(), nv,
                best.skeleton.joints.size(), runs);
    std::printf("  %-12s %8.4f s\n", "read", best_read);
    for (auto& [stage, s] : best.stage_seconds) std::printf("  %-12s %8.4f s\n", stage.c_str(), s);
    std::printf("  %-12s %8.4f s\n", "write_json", best_write);
    std::printf("  %-12s %8.4f s\n", "total", best_total);
    std::printf("  peak memory  %8.1f MB\n", ru.ru_maxrss / 1024.0);
    if (!json_out.empty()) std::ofstream(json_out, std::ios::binary) << json;
  } catch (const Error& e) {
    std::fprintf(stderr, "error [%s]: %s\n", to_string(e.code()), e.what());
    return 1;
  }
  return 0;
}
