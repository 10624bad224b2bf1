// quality_bench [MESH ...] [--extraction stable|qem] [--detail X]
// Issue 3's quality rules measured on each mesh (the tests assert them on the meshes where
// they hold; this prints them everywhere). Without MESH: the closed meshes of
// ../shared/meshes, mannequin-devil after hole filling (200 edges). Columns:
//   joints   the count (rule: 8..80) and "tree" when validate_skeleton takes it (one root,
//            parents first; knot1 has genus 1: a tree, not a loop)
//   inside   joints outside the input / bone samples outside (19 per bone; rule: 0 and 2%)
//   named    named extremities with a leaf within 0.05 diagonals, the worst distance, and
//            the leaves beyond them (rule: all, and at most 3 more leaves than named)
//   size     x0.001 and x1000: the same joint count and joints within 0.01 diagonals
//   Loop x1  leaf count and the leaf / joint distances after one Loop subdivision (0.03)
//   same     two runs give byte-identical skeleton JSON
// Distances are in bounding-box diagonals; "FAIL" marks a broken rule.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/exports.h"
#include "core/intake.h"
#include "core/pipeline.h"
#include "core/weights.h"
#include "core/winding_number.h"
#include "tests/skeleton_quality.h"

using namespace meshrig;

namespace {

const char* mark(bool ok) {
  return ok ? "" : " FAIL";
}

struct Tally {
  int met = 0, checked = 0;
  void add(bool ok) { ++checked, met += ok; }
};

void row(const std::string& path, const RigOptions& o, Tally& t) {
  const std::string name = path.substr(path.find_last_of('/') + 1);
  const Mesh m = quality::closed(name, read_mesh_file(path));
  const double diag = quality::diagonal(m.V);
  const auto t0 = std::chrono::steady_clock::now();
  const Skeleton s = rig_mesh(m, o).skeleton;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const size_t n = s.joints.size();
  bool tree = true;
  try {
    validate_skeleton(s);
  } catch (const Error&) {
    tree = false;
  }
  const bool count_ok = n >= 8 && n <= 80;
  t.add(tree && count_ok);

  const WindingNumber wn(m.V, m.F);
  const quality::InsideCheck in = quality::check_inside(wn, s);
  const bool inside_ok = in.passes();
  t.add(inside_ok);

  std::string named = "-";
  const std::vector<quality::Extremity> ex = quality::named_extremities(name, m);
  if (!ex.empty()) {
    const quality::ExtremityCheck c = quality::check_extremities(ex, s, diag);
    double worst = 0;
    for (double d : c.nearest_leaf) worst = std::max(worst, d / diag);
    const bool ok = c.passes();
    t.add(ok);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%zu/%zu, worst %.3f, +%zu%s", c.found(), c.named.size(), worst,
                  c.beyond.size(), mark(ok));
    named = buf;
  }

  std::string size;
  bool size_ok = true;
  for (double scale : {0.001, 1000.0}) {
    Mesh x = m;
    x.V *= scale;
    x.input_V *= scale;
    Skeleton k = rig_mesh(x, o).skeleton;
    for (auto& j : k.joints) j.position /= scale;
    const double d = quality::hausdorff(quality::positions(k), quality::positions(s)) / diag;
    size_ok = size_ok && k.joints.size() == n && d < 0.01;
    char buf[48];
    std::snprintf(buf, sizeof buf, "%s%zu %.3f", size.empty() ? "" : ", ", k.joints.size(), d);
    size += buf;
  }
  t.add(size_ok);

  const Skeleton sub = rig_mesh(quality::subdivided(m, 1), o).skeleton;
  const std::vector<int> la = quality::leaves(s), lb = quality::leaves(sub);
  const double leaf_d =
      quality::hausdorff(quality::positions(s, &la), quality::positions(sub, &lb)) / diag;
  const double joint_d = quality::hausdorff(quality::positions(s), quality::positions(sub)) / diag;
  const bool loop_ok = la.size() == lb.size() && leaf_d < 0.03 && joint_d < 0.03;
  t.add(loop_ok);

  const bool same =
      write_skeleton_json(m, s, nullptr) == write_skeleton_json(m, rig_mesh(m, o).skeleton, nullptr);
  t.add(same);

  std::printf(
      "| %s | %zu %s%s | %d / %d of %d%s | %s | %s%s | %zu -> %zu, %.3f / %.3f%s | %s | %.2f |\n",
      name.c_str(), n, tree ? "tree" : "NOT A TREE", mark(tree && count_ok), in.outside_joints,
      in.outside_samples, in.samples, mark(inside_ok), named.c_str(), size.c_str(), mark(size_ok),
      la.size(), lb.size(), leaf_d, joint_d, mark(loop_ok), same ? "yes" : "NO FAIL", seconds);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  RigOptions opt;
  opt.compute_weights = false;
  std::string mode = "stable";
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--extraction" && i + 1 < argc) {
        mode = extraction_name(argv[++i]);
        set_extraction(opt, mode);
      } else if (a == "--detail" && i + 1 < argc) {
        opt.detail = std::atof(argv[++i]);
        validate(opt);
      } else if (a.rfind("--", 0) == 0) {
        std::fprintf(stderr,
                     "usage: quality_bench [MESH ...] [--extraction stable|qem] [--detail X]\n");
        return 2;
      } else {
        paths.push_back(a);
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "quality_bench: %s\n", e.what());
    return 2;
  }
  if (paths.empty())
    for (const char* n :
         {"bull.off", "cactus.off", "camel.off", "cow.off", "dino.off", "elephant.off", "femur.off",
          "hand.off", "homer.off", "knot1.off", "man.off", "mannequin-devil.off"})
      paths.push_back(std::string(MESHRIG_SHARED_DIR) + "/meshes/" + n);
  std::printf("extraction: %s, detail %g\n\n", mode.c_str(), opt.detail);
  std::printf(
      "| mesh | joints | inside (joints / samples) | named (found, worst, beyond) | size "
      "(x0.001, x1000) | Loop x1 (leaves, leaf / joint distance) | same | seconds |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  Tally t;
  try {
    for (const std::string& path : paths) row(path, opt, t);
  } catch (const Error& e) {
    std::fprintf(stderr, "quality_bench: %s\n", e.what());
    return 1;
  }
  std::printf("\nrules met: %d of %d\n", t.met, t.checked);
  return 0;
}
