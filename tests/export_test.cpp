// The rig writers: COLLADA 1.5 structure and schema validity, GLB container and JSON,
// determinism, options. Real clients load the files in clients_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/exports.h"
#include "core/intake.h"
#include "core/rig_export.h"
#include "core/weights.h"
#include "tests/skin_fixtures.h"
#include "tests/test_util.h"

using namespace meshrig;
namespace fs = std::filesystem;

namespace {

struct Rig {
  Mesh mesh;
  Skeleton skeleton;
  SkinWeights weights;
};

Rig man_rig(int influences = 4) {
  Rig r;
  r.mesh = read_mesh_file(test::mesh_path("man.off").string());
  r.skeleton = test::man_skeleton();
  WeightsOptions o;
  o.max_influences = influences;
  r.weights = compute_weights(r.mesh, r.skeleton, o);
  return r;
}

// Runs the official COLLADA 1.5 schema check; returns xmllint's output ("" when valid).
std::string schema_errors(const std::string& dae) {
  test::TempDir dir;
  const fs::path f = dir.path() / "rig.dae";
  test::write_file(f, dae);
  const auto r = test::run(test::sh_quote((test::shared_dir() / "collada" / "validate").string()) + " " +
                           test::sh_quote(f.string()));
  return r.exit_code == 0 ? "" : r.out + r.err + " (exit " + std::to_string(r.exit_code) + ")";
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

nlohmann::json glb_json(const std::string& glb) {
  EXPECT_GE(glb.size(), 28u);
  EXPECT_EQ(u32(glb, 0), 0x46546C67u);
  EXPECT_EQ(u32(glb, 4), 2u);
  EXPECT_EQ(u32(glb, 8), glb.size());
  EXPECT_EQ(u32(glb, 16), 0x4E4F534Au);
  const std::uint32_t len = u32(glb, 12);
  EXPECT_EQ(len % 4, 0u);
  const std::size_t bin = 20 + len;
  EXPECT_EQ(u32(glb, bin + 4), 0x004E4942u);
  EXPECT_EQ(bin + 8 + u32(glb, bin), glb.size());
  return nlohmann::json::parse(glb.substr(20, len));
}

}  // namespace

TEST(Collada, ManValidatesAndHasTheDocumentedForm) {
  const Rig r = man_rig();
  const std::string dae = write_collada(r.mesh, r.skeleton, r.weights);
  EXPECT_EQ(schema_errors(dae), "");
  EXPECT_NE(dae.find("<COLLADA xmlns=\"http://www.collada.org/2008/03/COLLADASchema\" version=\"1.5.0\">"),
            std::string::npos);
  EXPECT_EQ(count(dae, "xmlns"), 1u);
  // asset order: created, modified, unit, up_axis
  const auto at = [&](const char* s) { return dae.find(s); };
  EXPECT_LT(at("<created>"), at("<modified>"));
  EXPECT_LT(at("<modified>"), at("<unit "));
  EXPECT_LT(at("<unit "), at("<up_axis>Y_UP</up_axis>"));
  EXPECT_NE(dae.find("<Name_array"), std::string::npos);
  EXPECT_EQ(dae.find("IDREF_array"), std::string::npos);
  EXPECT_EQ(count(dae, "type=\"JOINT\""), r.skeleton.joints.size());
  EXPECT_EQ(count(dae, "<accessor "), count(dae, "stride=\""));
  EXPECT_NE(dae.find("<vertex_weights count=\"" + std::to_string(r.mesh.input_V.rows()) + "\">"),
            std::string::npos);
  EXPECT_NE(dae.find("<skeleton>#pelvis</skeleton>"), std::string::npos);
  EXPECT_NE(dae.find("<node id=\"r_elbow\" sid=\"r_elbow\" name=\"r_elbow\" type=\"JOINT\">"), std::string::npos);
  // The elbow's matrix is its offset from the shoulder; its inverse bind matrix is minus its position.
  EXPECT_NE(dae.find("<matrix sid=\"transform\">1 0 0 -0.04 0 1 0 0.02 0 0 1 -0.15 0 0 0 1</matrix>"),
            std::string::npos);
  EXPECT_NE(dae.find("1 0 0 0.18 0 1 0 -0.04 0 0 1 -0.12 0 0 0 1"), std::string::npos);
  EXPECT_NE(dae.find("<triangles count=\"" + std::to_string(r.mesh.input_F.rows()) + "\">"), std::string::npos);
  EXPECT_NE(dae.find("semantic=\"NORMAL\""), std::string::npos);
  // Blender bone tails: one extra per joint (every joint here has a non-zero tip).
  EXPECT_EQ(count(dae, "<technique profile=\"blender\">"), r.skeleton.joints.size());
}

TEST(Collada, DeterministicWithOptions) {
  const Rig r = man_rig();
  ExportOptions o;
  o.up_axis = UpAxis::z;
  o.name = "the man";
  o.timestamp = "2026-01-02T03:04:05Z";
  const std::string a = write_collada(r.mesh, r.skeleton, r.weights, o);
  EXPECT_EQ(a, write_collada(r.mesh, r.skeleton, r.weights, o));
  EXPECT_NE(a.find("<up_axis>Z_UP</up_axis>"), std::string::npos);
  EXPECT_EQ(count(a, "2026-01-02T03:04:05Z"), 2u);
  EXPECT_NE(a.find("name=\"the man\""), std::string::npos);
  EXPECT_EQ(schema_errors(a), "");
}

TEST(Collada, AwkwardJointNamesStillValidate) {
  Rig r = man_rig();
  r.skeleton.joints[0].name = "1 hips & <pelvis>";
  r.skeleton.joints[1].name = "meshrig-skin";  // collides with an id of ours
  r.skeleton.joints[2].name = "chest";
  r.skeleton.joints[3].name = "chest?";        // sanitizes to "chest_"
  r.skeleton.joints[4].name = "chest_";        // then collides with it
  r.skeleton.joints[5].name = "épaule droite";
  const std::string dae = write_collada(r.mesh, r.skeleton, r.weights);
  EXPECT_EQ(schema_errors(dae), "");
  EXPECT_NE(dae.find("name=\"1 hips &amp; &lt;pelvis"), std::string::npos);
  EXPECT_NE(dae.find("id=\"chest__2\""), std::string::npos);
  EXPECT_NE(dae.find("id=\"meshrig-skin_2\""), std::string::npos);
}

TEST(Collada, EightInfluencesValidate) {
  const Rig r = man_rig(8);
  EXPECT_EQ(schema_errors(write_collada(r.mesh, r.skeleton, r.weights)), "");
}

TEST(Exports, RejectMismatchedInput) {
  Rig r = man_rig();
  SkinWeights short_w = r.weights;
  short_w.joints.conservativeResize(10, Eigen::NoChange);
  short_w.values.conservativeResize(10, Eigen::NoChange);
  EXPECT_THROW(write_collada(r.mesh, r.skeleton, short_w), Error);
  EXPECT_THROW(write_glb(r.mesh, r.skeleton, short_w), Error);
  SkinWeights bad_joint = r.weights;
  bad_joint.joints(0, 0) = 99;
  EXPECT_THROW(write_glb(r.mesh, r.skeleton, bad_joint), Error);
  Skeleton two_roots = r.skeleton;
  two_roots.joints[3].parent = -1;
  try {
    write_collada(r.mesh, two_roots, r.weights);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_skeleton);
  }
}

TEST(Glb, ContainerAndJson) {
  const Rig r = man_rig();
  const std::string glb = write_glb(r.mesh, r.skeleton, r.weights);
  EXPECT_EQ(glb, write_glb(r.mesh, r.skeleton, r.weights));
  const nlohmann::json j = glb_json(glb);
  EXPECT_EQ(j["asset"]["version"], "2.0");
  const auto& prim = j["meshes"][0]["primitives"][0];
  for (const char* a : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"}) EXPECT_TRUE(prim["attributes"].contains(a)) << a;
  EXPECT_FALSE(prim["attributes"].contains("JOINTS_1"));
  EXPECT_EQ(j["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"], r.mesh.input_V.rows());
  EXPECT_EQ(j["accessors"][prim["indices"].get<int>()]["count"], 3 * r.mesh.input_F.rows());
  const auto& skin = j["skins"][0];
  EXPECT_EQ(skin["joints"].size(), r.skeleton.joints.size());
  EXPECT_EQ(j["nodes"].size(), r.skeleton.joints.size() + 1);
  // The elbow node: translation relative to the shoulder.
  const auto& elbow = j["nodes"][1 + 6];
  EXPECT_EQ(elbow["name"], "r_elbow");
  EXPECT_NEAR(elbow["translation"][0].get<double>(), -0.04, 1e-12);
  EXPECT_NEAR(elbow["translation"][2].get<double>(), -0.15, 1e-12);
}

TEST(Glb, ZUpIsRotatedAndEightInfluencesUseTwoSets) {
  const Rig r = man_rig(8);
  ExportOptions o;
  o.up_axis = UpAxis::z;
  const nlohmann::json j = glb_json(write_glb(r.mesh, r.skeleton, r.weights, o));
  const auto& attr = j["meshes"][0]["primitives"][0]["attributes"];
  EXPECT_TRUE(attr.contains("JOINTS_1"));
  EXPECT_TRUE(attr.contains("WEIGHTS_1"));
  // man.off is 1 tall along z: after the rotation it is 1 tall along y.
  const auto& pos = j["accessors"][attr["POSITION"].get<int>()];
  EXPECT_NEAR(pos["max"][1].get<double>() - pos["min"][1].get<double>(), 1.0, 1e-6);
  // The pelvis (root) node at (x, z, -y).
  const auto& root = j["nodes"][1]["translation"];
  EXPECT_NEAR(root[0].get<double>(), -0.025, 1e-12);
  EXPECT_NEAR(root[1].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(root[2].get<double>(), 0.02, 1e-12);
}

// write_rig_files (COLLADA on its own thread) gives the single writers' bytes, with Z up and
// a name.
TEST(Exports, RigFilesAreTheSingleWritersBytes) {
  const Rig r = man_rig();
  ExportOptions o;
  o.up_axis = UpAxis::z;
  o.name = "man";
  const RigFiles f = write_rig_files(r.mesh, r.skeleton, r.weights, o);
  EXPECT_EQ(f.dae, write_collada(r.mesh, r.skeleton, r.weights, o));
  EXPECT_EQ(f.glb, write_glb(r.mesh, r.skeleton, r.weights, o));
  EXPECT_EQ(f.json, write_skeleton_json(r.mesh, r.skeleton, &r.weights));
}

// The exports' in-place number writer gives append()'s text and printf("%.9g")'s digits,
// also when it has to grow (started with no room) and for 0, -0, 1 and extreme values.
TEST(Exports, TextBufferWritesTheSameNumbersAsAppendAndPrintf) {
  std::mt19937_64 rng(7);
  std::vector<double> values = {0.0,  -0.0,   1.0,    -1.0,     0.5,        1e-300,
                                -4.9e-324, 1e300, 3.4e38, 1.17e-38, 123456789.0};
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-40, 40);
  for (int i = 0; i < 20000; ++i) values.push_back(std::ldexp(unit(rng), exponent(rng)));
  rig_export::TextBuffer floats, ints, g9;
  std::string want_floats, want_ints, want_g9;
  for (double v : values) {
    const float f = static_cast<float>(std::clamp(v, -3e38, 3e38));  // in float range
    floats.item(f);
    rig_export::append(want_floats, f);
    const int k = static_cast<int>(std::clamp(v, -2000.0, 2000.0) * 1e6);  // in int range
    ints.item(k);
    rig_export::append(want_ints, k);
    g9.number_g9(v);
    g9.put(',');
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g,", v == 0 ? 0.0 : v);
    want_g9 += buf;
  }
  EXPECT_EQ(floats.take(true), rig_export::trimmed(want_floats));
  EXPECT_EQ(ints.take(), want_ints);
  EXPECT_EQ(g9.take(), want_g9);
}
