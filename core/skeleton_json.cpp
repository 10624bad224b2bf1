// Skeleton JSON version 1: writer (deterministic bytes) and validating reader.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/exports.h"
#include "core/rig_export.h"

namespace meshrig {

namespace {

// The digits of printf's "%.9g" (std::to_chars with a precision is specified as that).
void append_number(std::string& out, double x) {
  if (x == 0) x = 0;  // no "-0"
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 9);
  out.append(buf, static_cast<std::size_t>(r.ptr - buf));
}

void append_string(std::string& out, const std::string& s) {
  out += nlohmann::json(s).dump();  // JSON escaping
}

[[noreturn]] void invalid(const std::string& why) {
  throw Error(ErrorCode::invalid_skeleton, "invalid skeleton: " + why);
}

}  // namespace

std::string write_skeleton_json(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights* weights) {
  std::string out = "{\"version\": 1,\n \"mesh\": {\"vertices\": ";
  out += std::to_string(mesh.input_V.rows()) + ", \"faces\": " + std::to_string(mesh.input_F.rows());
  if (mesh.holes_filled > 0)  // only after hole filling, so other files keep their bytes
    out += ", \"holes_filled\": " + std::to_string(mesh.holes_filled) +
           ", \"hole_edges_filled\": " + std::to_string(mesh.hole_edges_filled);
  out += "},\n \"joints\": [";
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& J = skeleton.joints[j];
    out += j ? ",\n  " : "\n  ";
    out += "{\"name\": ";
    append_string(out, J.name);
    out += ", \"parent\": ";
    out += J.parent < 0 ? std::string("null") : std::to_string(J.parent);
    out += ", \"position\": [";
    for (int k = 0; k < 3; ++k) {
      if (k) out += ", ";
      append_number(out, J.position[k]);
    }
    out += "]}";
  }
  out += "]";
  if (weights) {
    const int n = weights->influences;
    const std::size_t rows = std::size_t(weights->joints.rows());
    rig_export::TextBuffer t(out.size() + rows * n * 16 + 64);
    t.put(out);
    t.put(",\n \"weights\": {\"influences\": " + std::to_string(n) + ",\n  \"joints\": [");
    for (Eigen::Index i = 0; i < weights->joints.rows(); ++i) {
      if (i) t.put(',');
      t.put('[');
      for (int k = 0; k < n; ++k) {
        if (k) t.put(',');
        t.number(weights->joints(i, k));
      }
      t.put(']');
    }
    t.put("],\n  \"values\": [");
    for (Eigen::Index i = 0; i < weights->values.rows(); ++i) {
      if (i) t.put(',');
      t.put('[');
      for (int k = 0; k < n; ++k) {
        if (k) t.put(',');
        t.number_g9(weights->values(i, k));
      }
      t.put(']');
    }
    t.put("]}");
    out = t.take();
  }
  out += "}\n";
  return out;
}

Skeleton read_skeleton_json(std::string_view text) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    invalid(std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object()) invalid("the document is not an object");
  if (doc.contains("version") && doc["version"] != 1) invalid("unsupported version (expected 1)");
  if (!doc.contains("joints") || !doc["joints"].is_array()) invalid("no \"joints\" array");
  const auto& arr = doc["joints"];
  const size_t n = arr.size();
  if (n == 0) invalid("no joints");
  if (n > 100000) invalid("too many joints");
  Skeleton in;
  in.joints.resize(n);
  std::set<std::string> names;
  int root = -1;
  for (size_t j = 0; j < n; ++j) {
    const auto& o = arr[j];
    const std::string at = "joint " + std::to_string(j);
    if (!o.is_object()) invalid(at + " is not an object");
    if (!o.contains("name") || !o["name"].is_string() || o["name"].get<std::string>().empty())
      invalid(at + " has no name");
    Joint& J = in.joints[j];
    J.name = o["name"].get<std::string>();
    if (!names.insert(J.name).second) invalid("duplicate joint name \"" + J.name + "\"");
    if (!o.contains("parent") || o["parent"].is_null()) {
      if (root >= 0) invalid("more than one root (joints " + std::to_string(root) + " and " + std::to_string(j) + ")");
      root = int(j);
      J.parent = -1;
    } else {
      const auto& p = o["parent"];
      if (!p.is_number_integer()) invalid(at + ": parent is not an index");
      long long pi = p.get<long long>();
      if (pi < 0 || pi >= (long long)n || pi == (long long)j) invalid(at + ": parent index out of range");
      J.parent = int(pi);
    }
    if (!o.contains("position") || !o["position"].is_array() || o["position"].size() != 3)
      invalid(at + ": position is not 3 numbers");
    for (int k = 0; k < 3; ++k) {
      const auto& x = o["position"][k];
      if (!x.is_number()) invalid(at + ": position is not 3 numbers");
      double v = x.get<double>();
      if (!std::isfinite(v)) invalid(at + ": position is not finite");
      J.position[k] = v;
    }
  }
  if (root < 0) invalid("no root (a joint with parent null)");
  // Parents before children: kept if so, else reordered breadth-first from the root.
  // Joints the root does not reach form a cycle.
  std::vector<std::vector<int>> children(n);
  for (size_t j = 0; j < n; ++j)
    if (in.joints[j].parent >= 0) children[in.joints[j].parent].push_back(int(j));
  std::vector<int> order = {root}, new_index(n, -1);
  new_index[root] = 0;
  for (size_t q = 0; q < order.size(); ++q)
    for (int c : children[order[q]]) {
      new_index[c] = int(order.size());
      order.push_back(c);
    }
  if (order.size() != n) invalid("the parents form a cycle (not one tree)");
  bool ordered = root == 0;
  for (size_t j = 1; j < n && ordered; ++j) ordered = in.joints[j].parent < int(j);
  if (ordered) return in;  // already parents first: keep the file's order
  Skeleton out;
  out.joints.resize(n);
  for (size_t k = 0; k < n; ++k) {
    Joint J = in.joints[order[k]];
    if (J.parent >= 0) J.parent = new_index[J.parent];
    out.joints[k] = J;
  }
  return out;
}

}  // namespace meshrig
