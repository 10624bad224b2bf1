// `meshrig rig` with the skinning and export options: which files it writes, the
// skin-only path with a user skeleton (--skeleton) and its errors, and the extracted
// skeleton of man.off skinned, exported and checked by Blender, three.js and gltf-validator.
#include <gtest/gtest.h>

#include <map>

#include <nlohmann/json.hpp>

#include "core/exports.h"
#include "core/intake.h"
#include "tests/skin_fixtures.h"
#include "tests/test_util.h"

using namespace meshrig;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

test::RunResult rig(const std::string& args) {
  return test::run(test::sh_quote(test::meshrig_bin().string()) + " rig " + args);
}
std::string q(const fs::path& p) { return test::sh_quote(p.string()); }
std::string man() { return q(test::mesh_path("man.off")); }

json last_json_line(const std::string& out) {
  const std::size_t end = out.find_last_not_of('\n');
  const std::size_t start = out.rfind('\n', end);
  return json::parse(out.substr(start == std::string::npos ? 0 : start + 1));
}

}  // namespace

TEST(SkinCli, WritesTheThreeFilesWithWeights) {
  test::TempDir dir;
  const auto r = rig(man() + " -o " + q(dir.path()) + " --quiet --json --up-axis z --max-influences 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = last_json_line(r.out);
  EXPECT_EQ(summary["outputs"]["dae"], (dir.path() / "man.dae").string());
  EXPECT_EQ(summary["outputs"]["glb"], (dir.path() / "man.glb").string());
  EXPECT_EQ(summary["outputs"]["skeleton"], (dir.path() / "man.skeleton.json").string());
  EXPECT_TRUE(summary["stage_seconds"].contains("weights"));
  const std::string dae = test::read_file(dir.path() / "man.dae");
  EXPECT_NE(dae.find("<up_axis>Z_UP</up_axis>"), std::string::npos);
  const auto v = test::run(q(test::shared_dir() / "collada" / "validate") + " " + q(dir.path() / "man.dae"));
  EXPECT_EQ(v.exit_code, 0) << v.err;
  const json sk = json::parse(test::read_file(dir.path() / "man.skeleton.json"));
  ASSERT_TRUE(sk.contains("weights"));
  EXPECT_EQ(sk["weights"]["influences"], 3);
  EXPECT_EQ(sk["weights"]["joints"].size(), 17495u);
  EXPECT_EQ(sk["weights"]["values"].size(), 17495u);
  EXPECT_EQ(sk["weights"]["values"][0].size(), 3u);
  double sum = 0;
  for (const auto& x : sk["weights"]["values"][100]) sum += x.get<double>();
  EXPECT_NEAR(sum, 1.0, 1e-6);
}

TEST(SkinCli, OutputsPicksASubset) {
  test::TempDir dir;
  const auto r = rig(man() + " -o " + q(dir.path()) + " --quiet --outputs glb,json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "man.dae"));
  EXPECT_TRUE(fs::exists(dir.path() / "man.glb"));
  EXPECT_TRUE(fs::exists(dir.path() / "man.skeleton.json"));
  const auto bad = rig(man() + " -o " + q(dir.path()) + " --quiet --outputs dae,fbx");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("invalid_options"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("fbx"), std::string::npos) << bad.err;
  for (const char* opt : {"--max-influences 9", "--max-influences 0", "--up-axis x", "--outputs ''"}) {
    const auto e = rig(man() + " -o " + q(dir.path()) + " --quiet " + opt);
    EXPECT_EQ(e.exit_code, 2) << opt << ": " << e.err;
  }
}

// --extraction qem: another skeleton than the default (stable), the same one on every run;
// an unknown mode is an invalid_options usage error naming the modes.
TEST(SkinCli, ExtractionModeQemIsDeterministic) {
  test::TempDir a, b, d;
  const std::string homer = q(test::mesh_path("homer.off"));
  for (const auto* dir : {&a, &b})
    ASSERT_EQ(
        rig(homer + " -o " + q(dir->path()) + " --quiet --outputs json --extraction qem").exit_code,
        0);
  ASSERT_EQ(rig(homer + " -o " + q(d.path()) + " --quiet --outputs json").exit_code, 0);
  const std::string sa = test::read_file(a.path() / "homer.skeleton.json");
  EXPECT_EQ(sa, test::read_file(b.path() / "homer.skeleton.json"));
  EXPECT_NE(json::parse(sa)["joints"], json::parse(test::read_file(d.path() / "homer.skeleton.json"))["joints"]);
  EXPECT_GE(json::parse(sa)["joints"].size(), 8u);
  const auto bad = rig(homer + " -o " + q(d.path()) + " --quiet --extraction fast");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("invalid_options"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("\"stable\" or \"qem\""), std::string::npos) << bad.err;
}

TEST(SkinCli, SkeletonFileSkipsExtractionAndIsValidated) {
  test::TempDir dir;
  const Mesh m = read_mesh_file(test::mesh_path("man.off").string());
  const Skeleton s = test::man_skeleton();
  test::write_file(dir.path() / "s.json", write_skeleton_json(m, s, nullptr));
  const auto r = rig(man() + " -o " + q(dir.path() / "out") + " --quiet --json --skeleton " + q(dir.path() / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = last_json_line(r.out);
  EXPECT_EQ(summary["joints"], s.joints.size());
  EXPECT_FALSE(summary["stage_seconds"].contains("contraction"));
  EXPECT_TRUE(summary["stage_seconds"].contains("weights"));
  const Skeleton back = read_skeleton_json(test::read_file(dir.path() / "out" / "man.skeleton.json"));
  // The same tree (the reader may order joints breadth-first): compare by name.
  ASSERT_EQ(back.joints.size(), s.joints.size());
  std::map<std::string, const Joint*> by_name;
  for (const Joint& j : back.joints) by_name[j.name] = &j;
  for (const Joint& j : s.joints) {
    ASSERT_TRUE(by_name.count(j.name)) << j.name;
    const Joint& b = *by_name[j.name];
    EXPECT_EQ(b.parent < 0 ? "" : back.joints[b.parent].name, j.parent < 0 ? "" : s.joints[j.parent].name);
    EXPECT_LT((b.position - j.position).norm(), 1e-8) << j.name;
  }
  // Bad skeletons: clear typed errors, exit 1.
  const std::pair<const char*, const char*> bad[] = {
      {"{\"joints\": []}", "no joints"},
      {"{\"joints\": [{\"name\": \"a\", \"parent\": null, \"position\": [0,0,0]},"
       " {\"name\": \"b\", \"parent\": null, \"position\": [1,0,0]}]}", "root"},
      {"{\"joints\": [{\"name\": \"a\", \"parent\": null, \"position\": [0,0,0]},"
       " {\"name\": \"a\", \"parent\": 0, \"position\": [1,0,0]}]}", "a"},
      {"not json", "JSON"},
  };
  for (const auto& [text, needle] : bad) {
    test::write_file(dir.path() / "bad.json", text);
    const auto e = rig(man() + " -o " + q(dir.path() / "bad") + " --quiet --skeleton " + q(dir.path() / "bad.json"));
    EXPECT_EQ(e.exit_code, 1) << text;
    EXPECT_NE(e.err.find("invalid_skeleton"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find(needle), std::string::npos) << e.err;
  }
  const auto missing = rig(man() + " -o " + q(dir.path() / "bad") + " --quiet --skeleton " + q(dir.path() / "nope.json"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("io_error"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir.path() / "bad" / "man.dae"));
}

TEST(SkinCli, ExtractedManRigLoadsInTheClients) {
  test::TempDir dir;
  const auto r = rig(man() + " -o " + q(dir.path()) + " --quiet --json --up-axis z");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t joints = last_json_line(r.out)["joints"];
  const auto b = test::run(q(test::shared_dir() / "clients" / "blender-check") + " " + q(dir.path() / "man.dae"));
  const json bj = last_json_line(b.out);
  EXPECT_EQ(bj["armatures"], 1);
  EXPECT_EQ(bj["bones"], joints);
  EXPECT_EQ(bj["unweighted_vertices"], 0);
  EXPECT_LT(bj["weight_sum_max_err"].get<double>(), 1e-3);
  EXPECT_GT(bj["pose_moved_vertices"].get<int>(), 0);
  const fs::path clients = test::source_dir() / "tests" / "clients";
  for (const char* f : {"man.dae", "man.glb"}) {
    const json t = last_json_line(test::run("node " + q(clients / "three-load.mjs") + " " + q(dir.path() / f)).out);
    EXPECT_EQ(t["skinnedMeshes"], 1) << f;
    EXPECT_EQ(t["bones"], joints) << f;
    EXPECT_EQ(t["unweightedVertices"], 0) << f;
  }
  const json v = last_json_line(test::run("node " + q(clients / "gltf-validate.mjs") + " " + q(dir.path() / "man.glb")).out);
  EXPECT_EQ(v["errors"], 0) << v.dump();
}
