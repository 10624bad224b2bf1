// A quick run of the benchmark tool (the real benchmark is scripts/bench.sh, not a test):
// one small mesh, no CGAL; the table, JSON and plot come out and hold the run.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace fs = std::filesystem;
using meshrig::test::run;
using meshrig::test::sh_quote;

namespace {
// Beside the meshrig binary's build tree: build/bench/meshrig_bench.
fs::path bench_bin(const std::string& name = "meshrig_bench") {
  const fs::path dir = meshrig::test::meshrig_bin().parent_path();
  for (const fs::path& p : {dir / "bench" / name, dir.parent_path() / "bench" / name})
    if (fs::exists(p)) return p;
  return dir / "bench" / name;
}
}  // namespace

TEST(BenchSmoke, SuiteOnElephantWritesTableJsonAndPlot) {
  if (!fs::exists(bench_bin())) GTEST_SKIP() << "meshrig_bench not built (MESHRIG_BUILD_BENCH=OFF)";
  meshrig::test::TempDir tmp;
  const auto out = tmp.path() / "results";
  auto r = run(sh_quote(bench_bin().string()) +
               " suite --meshes 'elephant:0,1' --no-cgal --repeat 1 --format off" + " --out " +
               sh_quote(out.string()) + " --data " + sh_quote((tmp.path() / "data").string()) +
               " --shared " + sh_quote(meshrig::test::shared_dir().string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"latest.md", "latest.json", "latest.svg"})
    ASSERT_TRUE(fs::exists(out / f)) << f;
  const auto doc = nlohmann::json::parse(meshrig::test::read_file(out / "latest.json"));
  ASSERT_EQ(doc["results"].size(), 2u);
  const auto& base = doc["results"][0];
  EXPECT_EQ(base["label"], "elephant-0");
  EXPECT_EQ(base["vertices"], 2775);
  EXPECT_EQ(doc["results"][1]["vertices"], 2775 + 3 * 5558 / 2);  // one Loop level: V + E
  const std::string md = meshrig::test::read_file(out / "latest.md");
  EXPECT_NE(md.find("| elephant-1 | 11112 |"), std::string::npos) << md;
  const std::string svg = meshrig::test::read_file(out / "latest.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  if (system("command -v xmllint >/dev/null 2>&1") == 0) {
    auto x = run("xmllint --noout " + sh_quote((out / "latest.svg").string()));
    EXPECT_EQ(x.exit_code, 0) << x.err;
  }
  if (base.contains("error") &&
      base["error"].get<std::string>().find("not built yet") != std::string::npos)
    GTEST_SKIP() << "pipeline not on main yet: " << base["error"];
  ASSERT_TRUE(base.contains("total_seconds")) << base.dump();
  EXPECT_GT(base["total_seconds"].get<double>(), 0.0);
  std::vector<std::string> names;
  for (const auto& s : base["stages"]) names.push_back(s["name"]);
  ASSERT_GE(names.size(), 5u);
  EXPECT_EQ(names.front(), "read");
  EXPECT_EQ(names.back(), "write_exports");  // skeleton JSON, COLLADA and GLB, overlapped
  EXPECT_GT(base["peak_rss_mb"].get<double>(), 1.0);
  EXPECT_GT(base["quality"]["joints"].get<int>(), 1);
  EXPECT_GT(base["quality"]["inside_fraction"].get<double>(), 0.5);
  EXPECT_GT(base["output_bytes"]["glb"].get<long>(), 2775 * 12);
}

// The stability benchmark on the hand: the mesh as read is at distance 0 from itself (leaves,
// joints and root), and every variant (four jitters, one subdivision) gets a row with finite
// distances.
TEST(BenchSmoke, StabilityOnHandPrintsEveryVariant) {
  const fs::path bin = bench_bin("stability_bench");
  if (!fs::exists(bin)) GTEST_SKIP() << "stability_bench not built (MESHRIG_BUILD_BENCH=OFF)";
  auto r =
      run(sh_quote(bin.string()) + " " + sh_quote(meshrig::test::mesh_path("hand.off").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const size_t as_read = r.out.find("| hand.off | as read |");
  ASSERT_NE(as_read, std::string::npos) << r.out;
  const std::string line = r.out.substr(as_read, r.out.find('\n', as_read) - as_read);
  EXPECT_NE(line.find("| 0.000 | 0.000 | 0.000 |"), std::string::npos) << line;
  int rows = 0;
  for (size_t at = r.out.find("| hand.off |"); at != std::string::npos;
       at = r.out.find("| hand.off |", at + 1))
    ++rows;
  EXPECT_EQ(rows, 6) << r.out;
  EXPECT_NE(r.out.find("| hand.off | Loop x1 |"), std::string::npos);
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
}

// The skeleton benchmark in both extraction modes on the hand: every stage and the total
// are printed; a bad mode is refused with the core's message.
TEST(BenchSmoke, SkeletonBenchPrintsStagesInBothModes) {
  const fs::path bin = bench_bin("skeleton_bench");
  if (!fs::exists(bin)) GTEST_SKIP() << "skeleton_bench not built (MESHRIG_BUILD_BENCH=OFF)";
  const std::string mesh = sh_quote(meshrig::test::mesh_path("hand.off").string());
  for (const char* mode : {"stable", "qem"}) {
    SCOPED_TRACE(mode);
    auto r = run(sh_quote(bin.string()) + " " + mesh + " --runs 1 --extraction " + mode);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* stage : {"decimation", "contraction", "surgery", "joint_tree", "total"})
      EXPECT_NE(r.out.find(stage), std::string::npos) << r.out;
  }
  auto bad = run(sh_quote(bin.string()) + " " + mesh + " --extraction fast");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("extraction must be"), std::string::npos) << bad.err;
}

TEST(BenchSmoke, QualityBenchPrintsTheRulesInBothModes) {
  const fs::path bin = bench_bin("quality_bench");
  if (!fs::exists(bin)) GTEST_SKIP() << "quality_bench not built (MESHRIG_BUILD_BENCH=OFF)";
  const std::string mesh = sh_quote(meshrig::test::mesh_path("hand.off").string());
  for (const char* mode : {"stable", "qem"}) {
    SCOPED_TRACE(mode);
    auto r = run(sh_quote(bin.string()) + " " + mesh + " --extraction " + mode);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string("extraction: ") + mode), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| hand.off | "), std::string::npos) << r.out;
    // The fist's extremity (its thumb) is found in both modes, as the tests assert.
    EXPECT_NE(r.out.find("1/1, worst"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("rules met: "), std::string::npos) << r.out;
  }
  auto bad = run(sh_quote(bin.string()) + " " + mesh + " --extraction fast");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("extraction must be"), std::string::npos) << bad.err;
  auto fine = run(sh_quote(bin.string()) + " " + mesh + " --detail 1");
  ASSERT_EQ(fine.exit_code, 0) << fine.err;
  EXPECT_NE(fine.out.find("extraction: stable, detail 1"), std::string::npos) << fine.out;
  auto out_of_range = run(sh_quote(bin.string()) + " " + mesh + " --detail 2");
  EXPECT_EQ(out_of_range.exit_code, 2);
  EXPECT_NE(out_of_range.err.find("detail must be"), std::string::npos) << out_of_range.err;
}
