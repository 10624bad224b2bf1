// stability_bench [MESH ...] [--proxy N] [--remesh] [--laplacian
// cotangent|fixed|intrinsic-delaunay] [--chain-spacing X] [--extraction stable|qem] How far the
// skeleton moves when the input barely changes. For each mesh (default: the five characters of
// shared/meshes) it rigs the mesh as read, then (a) the mesh with every coordinate moved by a
// deterministic pseudo-random offset in [-A/2, A/2] diagonals, for A = 1e-6 .. 1e-3, and (b) the
// mesh after one Loop subdivision (issue 3's bound: 0.03), and prints each variant's joint and leaf
// counts, the Hausdorff distances (in diagonals) of its leaves and of all its joints to those of
// the mesh as read, and how far its root moved (the Hausdorff distances do not see a root that
// jumps to another junction: the bones then point the other way).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/intake.h"
#include "core/pipeline.h"
#include "tests/skeleton_quality.h"

using namespace meshrig;

namespace {

Skeleton skeleton_of(const Mesh& m, const RigOptions& o) {
  return rig_mesh(m, o).skeleton;
}

void row(const char* mesh, const char* variant, const Skeleton& ref, const Skeleton& s,
         double diag) {
  std::vector<int> la = quality::leaves(ref), lb = quality::leaves(s);
  double leaf_h =
      quality::hausdorff(quality::positions(ref, &la), quality::positions(s, &lb)) / diag;
  double joint_h = quality::hausdorff(quality::positions(ref), quality::positions(s)) / diag;
  double root_d = (ref.joints[0].position - s.joints[0].position).norm() / diag;
  std::printf("| %s | %s | %zu | %zu | %.3f | %.3f | %.3f |\n", mesh, variant, s.joints.size(),
              lb.size(), leaf_h, joint_h, root_d);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  RigOptions opt;
  opt.compute_weights = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--proxy" && i + 1 < argc)
      opt.proxy_vertices = std::atoi(argv[++i]);
    else if (a == "--remesh")
      opt.remesh_proxy = true;
    else if (a == "--laplacian" && i + 1 < argc) {
      std::string l = argv[++i];
      if (l == "cotangent")
        opt.contraction_laplacian = ContractionLaplacian::cotangent;
      else if (l == "fixed")
        opt.contraction_laplacian = ContractionLaplacian::fixed;
      else if (l == "intrinsic-delaunay")
        opt.contraction_laplacian = ContractionLaplacian::intrinsic_delaunay;
      else {
        std::fprintf(stderr, "--laplacian: cotangent, fixed or intrinsic-delaunay\n");
        return 2;
      }
    } else if (a == "--chain-spacing" && i + 1 < argc) {
      opt.fit.chain_spacing = std::atof(argv[++i]);
    } else if (a == "--extraction" && i + 1 < argc) {
      set_extraction(opt, argv[++i]);
    } else if (a.rfind("--", 0) == 0) {
      std::fprintf(stderr,
                   "usage: stability_bench [MESH ...] [--proxy N] [--remesh] [--laplacian "
                   "cotangent|fixed|intrinsic-delaunay] [--chain-spacing X] [--extraction "
                   "stable|qem]\n");
      return 2;
    } else
      paths.push_back(a);
  }
  if (paths.empty())
    for (const char* n : {"hand.off", "man.off", "homer.off", "elephant.off", "camel.off"})
      paths.push_back(std::string(MESHRIG_SHARED_DIR) + "/meshes/" + n);
  std::printf(
      "| mesh | variant | joints | leaves | leaf distance | joint distance | root distance |\n"
      "| --- | --- | --- | --- | --- | --- | --- |\n");
  try {
    for (const std::string& path : paths) {
      const std::string name = path.substr(path.find_last_of('/') + 1);
      const Mesh m = read_mesh_file(path);
      const double diag = quality::diagonal(m.V);
      const Skeleton ref = skeleton_of(m, opt);
      row(name.c_str(), "as read", ref, ref, diag);
      for (double a : {1e-6, 1e-5, 1e-4, 1e-3}) {
        Mesh j = m;
        quality::jitter(j.V, a * diag);
        char label[32];
        std::snprintf(label, sizeof label, "jitter %.0e", a);
        row(name.c_str(), label, ref, skeleton_of(j, opt), diag);
      }
      row(name.c_str(), "Loop x1", ref, skeleton_of(quality::subdivided(m, 1), opt), diag);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "stability_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
