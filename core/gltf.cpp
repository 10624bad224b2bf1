// write_glb: glTF 2.0 binary (one JSON chunk written with nlohmann_json, one BIN chunk).
// Node 0 is the skinned mesh; nodes 1..J are the joints in skeleton order, each with a
// translation relative to its parent (world-aligned axes), so inverse bind matrices are
// pure translations by minus the joint's rest position.
#include <cstdint>
#include <cstring>

#include <nlohmann/json.hpp>

#include "core/exports.h"
#include "core/rig_export.h"

namespace meshrig {

namespace {

using json = nlohmann::json;

constexpr int kFloat = 5126, kUByte = 5121, kUShort = 5123, kUInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct Bin {
  std::string bytes;
  json views = json::array();
  // Appends raw data as one bufferView (4-byte aligned); returns its index.
  int add(const void* data, std::size_t size, int target) {
    while (bytes.size() % 4) bytes.push_back('\0');
    json v = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", size}};
    if (target) v["target"] = target;
    bytes.append(static_cast<const char*>(data), size);
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }
};

void put_u32(std::string& s, std::uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // glTF is little-endian, as is every platform we build for
  s.append(b, 4);
}

}  // namespace

std::string write_glb(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& w,
                      const ExportOptions& options) {
  rig_export::check(mesh, skeleton, w);
  const std::size_t n = static_cast<std::size_t>(mesh.input_V.rows());
  const std::size_t nf = static_cast<std::size_t>(mesh.input_F.rows());
  const int J = static_cast<int>(skeleton.joints.size());
  const bool zup = options.up_axis == UpAxis::z;
  // Mesh coordinates to glTF's +Y up.
  const auto to_gltf = [zup](const Eigen::Vector3d& p) {
    return zup ? Eigen::Vector3d(p.x(), p.z(), -p.y()) : p;
  };

  Bin bin;
  {  // every buffer view below, each padded to 4 bytes: no regrowth of a big buffer
    const std::size_t sets = (static_cast<std::size_t>(w.values.cols()) + 3) / 4;
    rig_export::reserve_huge(bin.bytes, n * 24 + sets * n * (J <= 256 ? 20 : 24) + nf * 12 + std::size_t(J) * 64 +
                      4 * (4 + 2 * sets));
  }
  json accessors = json::array();
  const auto accessor = [&](int view, int type, std::size_t count, const char* shape) {
    accessors.push_back({{"bufferView", view}, {"componentType", type}, {"count", count}, {"type", shape}});
    return static_cast<int>(accessors.size()) - 1;
  };

  std::vector<float> pos(n * 3), nor(n * 3);
  const Eigen::MatrixXd N = rig_export::input_normals(mesh);
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = to_gltf(mesh.input_V.row(i).transpose());
    Eigen::Vector3f q = to_gltf(N.row(i).transpose()).cast<float>();
    q.normalize();  // unit length in float, as the validator checks
    for (int c = 0; c < 3; ++c) {
      pos[3 * i + c] = static_cast<float>(p(c));
      nor[3 * i + c] = q(c);
      lo[c] = i ? std::min(lo[c], pos[3 * i + c]) : pos[3 * i + c];
      hi[c] = i ? std::max(hi[c], pos[3 * i + c]) : pos[3 * i + c];
    }
  }
  json attributes;
  attributes["POSITION"] = accessor(bin.add(pos.data(), pos.size() * 4, kArrayBuffer), kFloat, n, "VEC3");
  accessors.back()["min"] = {lo[0], lo[1], lo[2]};
  accessors.back()["max"] = {hi[0], hi[1], hi[2]};
  attributes["NORMAL"] = accessor(bin.add(nor.data(), nor.size() * 4, kArrayBuffer), kFloat, n, "VEC3");

  // Influences in sets of four; weights renormalized in float so each row sums to 1.
  const int infl = static_cast<int>(w.values.cols());
  const int sets = (infl + 3) / 4;
  std::vector<float> wf(n * 4 * sets, 0.0f);
  std::vector<std::uint16_t> jf(n * 4 * sets, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0;
    for (int k = 0; k < infl; ++k) sum += w.values(i, k);
    for (int k = 0; k < infl; ++k) {
      const std::size_t at = (k / 4) * n * 4 + i * 4 + k % 4;
      const bool on = w.values(i, k) > 0 && sum > 0;
      wf[at] = on ? static_cast<float>(w.values(i, k) / sum) : 0.0f;
      jf[at] = on ? static_cast<std::uint16_t>(w.joints(i, k)) : 0;
    }
    if (!(sum > 0)) wf[i * 4] = 1.0f;  // cannot happen for compute_weights output
  }
  for (int s = 0; s < sets; ++s) {
    const std::string sfx = "_" + std::to_string(s);
    if (J <= 256) {
      std::vector<std::uint8_t> j8(jf.begin() + s * n * 4, jf.begin() + (s + 1) * n * 4);
      attributes["JOINTS" + sfx] = accessor(bin.add(j8.data(), j8.size(), kArrayBuffer), kUByte, n, "VEC4");
    } else {
      attributes["JOINTS" + sfx] =
          accessor(bin.add(jf.data() + s * n * 4, n * 4 * 2, kArrayBuffer), kUShort, n, "VEC4");
    }
    attributes["WEIGHTS" + sfx] =
        accessor(bin.add(wf.data() + s * n * 4, n * 4 * 4, kArrayBuffer), kFloat, n, "VEC4");
  }
  std::vector<std::uint32_t> idx(nf * 3);
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) idx[3 * f + c] = static_cast<std::uint32_t>(mesh.input_F(f, c));
  const int indices = accessor(bin.add(idx.data(), idx.size() * 4, kElementArrayBuffer), kUInt, nf * 3, "SCALAR");

  // Inverse bind matrices (column-major): translation by minus the rest position.
  std::vector<float> ibm(static_cast<std::size_t>(J) * 16, 0.0f);
  json nodes = json::array();
  nodes.push_back({{"name", options.name}, {"mesh", 0}, {"skin", 0}});
  std::vector<json> children(J, json::array());
  for (int k = 0; k < J; ++k) {
    const Joint& j = skeleton.joints[k];
    const Eigen::Vector3d p = to_gltf(j.position);
    float* m = &ibm[16 * k];
    m[0] = m[5] = m[10] = m[15] = 1.0f;
    for (int c = 0; c < 3; ++c) m[12 + c] = static_cast<float>(-p(c));
    const Eigen::Vector3d rel = j.parent < 0 ? p : Eigen::Vector3d(p - to_gltf(skeleton.joints[j.parent].position));
    json node = {{"name", j.name}};
    if (!rel.isZero(0)) node["translation"] = {rel.x(), rel.y(), rel.z()};
    nodes.push_back(node);
    if (j.parent >= 0) children[j.parent].push_back(k + 1);
  }
  for (int k = 0; k < J; ++k)
    if (!children[k].empty()) nodes[k + 1]["children"] = children[k];
  const int ibm_acc = accessor(bin.add(ibm.data(), ibm.size() * 4, 0), kFloat, J, "MAT4");

  json joints = json::array();
  for (int k = 0; k < J; ++k) joints.push_back(k + 1);
  while (bin.bytes.size() % 4) bin.bytes.push_back('\0');
  json doc = {
      {"asset", {{"version", "2.0"}, {"generator", "meshrig 0.1.0"}}},
      {"scene", 0},
      {"scenes", json::array({{{"name", options.name}, {"nodes", {0, 1}}}})},
      {"nodes", nodes},
      {"meshes", json::array({{{"name", options.name},
                               {"primitives", json::array({{{"attributes", attributes},
                                                            {"indices", indices},
                                                            {"mode", 4}}})}}})},
      {"skins", json::array({{{"name", options.name + " skin"},
                              {"inverseBindMatrices", ibm_acc},
                              {"skeleton", 1},
                              {"joints", joints}}})},
      {"accessors", accessors},
      {"bufferViews", bin.views},
      {"buffers", json::array({{{"byteLength", bin.bytes.size()}}})},
  };
  std::string js = doc.dump();
  while (js.size() % 4) js.push_back(' ');

  std::string out;
  rig_export::reserve_huge(out, 12 + 8 + js.size() + 8 + bin.bytes.size());
  put_u32(out, 0x46546C67u);  // "glTF"
  put_u32(out, 2);
  put_u32(out, static_cast<std::uint32_t>(12 + 8 + js.size() + 8 + bin.bytes.size()));
  put_u32(out, static_cast<std::uint32_t>(js.size()));
  put_u32(out, 0x4E4F534Au);  // "JSON"
  out += js;
  put_u32(out, static_cast<std::uint32_t>(bin.bytes.size()));
  put_u32(out, 0x004E4942u);  // "BIN\0"
  out += bin.bytes;
  return out;
}

}  // namespace meshrig
