// write_collada: COLLADA 1.5.0 with pugixml, in the form Blender, Assimp and three.js
// all load (shared/docs/collada.md): ids on geometry and controller, a Name_array joint
// source, stride on every accessor, JOINT nodes with id = sid, <skeleton> in the
// instance_controller, asset created/modified/unit/up_axis in schema order.
#include <sstream>
#include <exception>
#include <stdexcept>
#include <thread>
#include <vector>

#include <pugixml.hpp>

#include "core/exports.h"
#include "core/rig_export.h"

namespace meshrig {

namespace {

using rig_export::append;
using rig_export::trimmed;

// Big number lists bypass pugixml (which would copy and scan them for escapes): the
// document holds a marker per list, replaced by the list after saving.
struct Payloads {
  std::vector<std::string> lists;
  void set(pugi::xml_node node, std::string& data) {
    node.text().set(("@meshrig-payload-" + std::to_string(lists.size()) + "@").c_str());
    lists.push_back(std::move(trimmed(data)));
    data = std::string();
  }
  std::string splice(const std::string& xml) const {
    std::size_t total = xml.size();
    for (const auto& l : lists) total += l.size();
    std::string out;
    rig_export::reserve_huge(out, total);
    std::size_t pos = 0;
    for (std::size_t k = 0; k < lists.size(); ++k) {
      const std::string marker = ">@meshrig-payload-" + std::to_string(k) + "@<";
      const std::size_t at = xml.find(marker, pos);
      if (at == std::string::npos) throw std::logic_error("collada: payload marker lost");
      out.append(xml, pos, at + 1 - pos);
      out += lists[k];
      pos = at + marker.size() - 1;
    }
    out.append(xml, pos, std::string::npos);
    return out;
  }
};

// A <source> with a float_array (or Name_array) and an accessor over it.
void add_source(Payloads& payloads, pugi::xml_node parent, const std::string& id, const char* array_tag,
                std::string& data, std::size_t values, std::size_t stride,
                std::initializer_list<std::pair<const char*, const char*>> params) {
  pugi::xml_node src = parent.append_child("source");
  src.append_attribute("id") = id.c_str();
  pugi::xml_node arr = src.append_child(array_tag);
  const std::string aid = id + "-array";
  arr.append_attribute("id") = aid.c_str();
  arr.append_attribute("count") = static_cast<unsigned long long>(values);
  payloads.set(arr, data);
  pugi::xml_node acc = src.append_child("technique_common").append_child("accessor");
  acc.append_attribute("source") = ("#" + aid).c_str();
  acc.append_attribute("count") = static_cast<unsigned long long>(stride ? values / stride : 0);
  acc.append_attribute("stride") = static_cast<unsigned long long>(stride);
  for (const auto& [name, type] : params) {
    pugi::xml_node p = acc.append_child("param");
    if (name) p.append_attribute("name") = name;
    p.append_attribute("type") = type;
  }
}

std::string translation(const Eigen::Vector3d& t) {
  std::string s;
  const double m[16] = {1, 0, 0, t.x(), 0, 1, 0, t.y(), 0, 0, 1, t.z(), 0, 0, 0, 1};
  for (double v : m) append(s, static_cast<float>(v));  // float: what clients read
  return trimmed(s);
}

}  // namespace

namespace rig_export {

std::string collada_positions(const Mesh& mesh) {
  const Eigen::Index n = mesh.input_V.rows();
  TextBuffer t(static_cast<std::size_t>(n) * 3 * 16);  // the longest float form: no regrowth
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) t.item(static_cast<float>(mesh.input_V(i, c)));
  return t.take(true);
}

std::string collada_normals(const Eigen::MatrixXd& N) {
  TextBuffer t(static_cast<std::size_t>(N.rows()) * 3 * 16);
  for (Eigen::Index i = 0; i < N.rows(); ++i)
    for (int c = 0; c < 3; ++c) t.item(static_cast<float>(N(i, c)));
  return t.take(true);
}

std::string collada_triangles(const Mesh& mesh) {
  const Eigen::Index nf = mesh.input_F.rows();
  TextBuffer t(static_cast<std::size_t>(nf) * 6 * 8);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      t.item(mesh.input_F(f, c));  // VERTEX and NORMAL index
      t.item(mesh.input_F(f, c));
    }
  return t.take(true);
}

}  // namespace rig_export

std::string write_collada(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& w,
                          const ExportOptions& options) {
  rig_export::check(mesh, skeleton, w);
  const Eigen::Index n = mesh.input_V.rows(), nf = mesh.input_F.rows();
  const int J = static_cast<int>(skeleton.joints.size());
  const std::string geom = "meshrig-geometry", skin = "meshrig-skin";
  const std::vector<std::string> ids =
      rig_export::joint_ids(skeleton, {geom, skin, "meshrig-scene", "meshrig-mesh",
                                       geom + "-positions", geom + "-normals", geom + "-vertices",
                                       skin + "-joints", skin + "-bind_poses", skin + "-weights"});

  Payloads payloads;
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "utf-8";
  pugi::xml_node root = doc.append_child("COLLADA");
  root.append_attribute("xmlns") = "http://www.collada.org/2008/03/COLLADASchema";
  root.append_attribute("version") = "1.5.0";

  pugi::xml_node asset = root.append_child("asset");
  asset.append_child("contributor").append_child("authoring_tool").text().set("meshrig 0.1.0");
  asset.append_child("created").text().set(options.timestamp.c_str());
  asset.append_child("modified").text().set(options.timestamp.c_str());
  pugi::xml_node unit = asset.append_child("unit");
  unit.append_attribute("name") = "meter";
  unit.append_attribute("meter") = "1";
  asset.append_child("up_axis").text().set(options.up_axis == UpAxis::z ? "Z_UP" : "Y_UP");

  // Geometry: input vertices in input order, triangles with a VERTEX and a NORMAL index.
  pugi::xml_node g = root.append_child("library_geometries").append_child("geometry");
  g.append_attribute("id") = geom.c_str();
  g.append_attribute("name") = options.name.c_str();
  pugi::xml_node m = g.append_child("mesh");
  // The big number lists, formatted on three threads.
  std::string buf, positions, normals, tri_p, weights_list, vcount, v;
  int nw = 0;
  std::exception_ptr failure[2];
  std::thread geometry_lists([&] {
    try {
      positions = rig_export::collada_positions(mesh);
      normals = rig_export::collada_normals(rig_export::input_normals(mesh));
    } catch (...) { failure[0] = std::current_exception(); }
  });
  std::thread triangle_list([&] {
    try {
      tri_p = rig_export::collada_triangles(mesh);
    } catch (...) { failure[1] = std::current_exception(); }
  });
  {
    // Sized for the usual forms (a list grows if longer).
    const std::size_t influences = static_cast<std::size_t>(n) * static_cast<std::size_t>(w.values.cols());
    rig_export::TextBuffer tw(influences * 12), tv(influences * 2 * 8), tc(static_cast<std::size_t>(n) * 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      int c = 0;
      for (int k = 0; k < w.values.cols(); ++k) {
        if (!(w.values(i, k) > 0)) continue;
        tw.item(static_cast<float>(w.values(i, k)));
        tv.item(w.joints(i, k));
        tv.item(nw++);
        ++c;
      }
      tc.item(c);
    }
    weights_list = tw.take(true);
    v = tv.take(true);
    vcount = tc.take(true);
  }
  geometry_lists.join();
  triangle_list.join();
  for (const auto& f : failure)
    if (f) std::rethrow_exception(f);

  add_source(payloads, m, geom + "-positions", "float_array", positions, n * 3, 3,
             {{"X", "float"}, {"Y", "float"}, {"Z", "float"}});
  add_source(payloads, m, geom + "-normals", "float_array", normals, n * 3, 3,
             {{"X", "float"}, {"Y", "float"}, {"Z", "float"}});
  pugi::xml_node verts = m.append_child("vertices");
  verts.append_attribute("id") = (geom + "-vertices").c_str();
  pugi::xml_node vin = verts.append_child("input");
  vin.append_attribute("semantic") = "POSITION";
  vin.append_attribute("source") = ("#" + geom + "-positions").c_str();
  pugi::xml_node tris = m.append_child("triangles");
  tris.append_attribute("count") = static_cast<unsigned long long>(nf);
  const char* semantics[2][3] = {{"VERTEX", "-vertices", "0"}, {"NORMAL", "-normals", "1"}};
  for (const auto& s : semantics) {
    pugi::xml_node in = tris.append_child("input");
    in.append_attribute("semantic") = s[0];
    in.append_attribute("source") = ("#" + geom + s[1]).c_str();
    in.append_attribute("offset") = s[2];
  }
  payloads.set(tris.append_child("p"), tri_p);

  // Skin controller.
  pugi::xml_node ctrl = root.append_child("library_controllers").append_child("controller");
  ctrl.append_attribute("id") = skin.c_str();
  ctrl.append_attribute("name") = (options.name + " skin").c_str();
  pugi::xml_node sk = ctrl.append_child("skin");
  sk.append_attribute("source") = ("#" + geom).c_str();
  sk.append_child("bind_shape_matrix").text().set(translation(Eigen::Vector3d::Zero()).c_str());
  buf.clear();
  for (const std::string& id : ids) buf += id + " ";
  add_source(payloads, sk, skin + "-joints", "Name_array", buf, J, 1, {{"JOINT", "name"}});
  buf.clear();
  for (const Joint& j : skeleton.joints) buf += translation(-j.position) + " ";
  add_source(payloads, sk, skin + "-bind_poses", "float_array", buf, static_cast<std::size_t>(J) * 16, 16,
             {{"TRANSFORM", "float4x4"}});
  add_source(payloads, sk, skin + "-weights", "float_array", weights_list, nw, 1, {{"WEIGHT", "float"}});
  pugi::xml_node joints = sk.append_child("joints");
  const char* jin[2][2] = {{"JOINT", "-joints"}, {"INV_BIND_MATRIX", "-bind_poses"}};
  for (const auto& s : jin) {
    pugi::xml_node in = joints.append_child("input");
    in.append_attribute("semantic") = s[0];
    in.append_attribute("source") = ("#" + skin + s[1]).c_str();
  }
  pugi::xml_node vw = sk.append_child("vertex_weights");
  vw.append_attribute("count") = static_cast<unsigned long long>(n);
  const char* win[2][3] = {{"JOINT", "-joints", "0"}, {"WEIGHT", "-weights", "1"}};
  for (const auto& s : win) {
    pugi::xml_node in = vw.append_child("input");
    in.append_attribute("semantic") = s[0];
    in.append_attribute("source") = ("#" + skin + s[1]).c_str();
    in.append_attribute("offset") = s[2];
  }
  payloads.set(vw.append_child("vcount"), vcount);
  payloads.set(vw.append_child("v"), v);

  // Scene: the skinned mesh node, then the joint tree (parents precede children).
  pugi::xml_node vs = root.append_child("library_visual_scenes").append_child("visual_scene");
  vs.append_attribute("id") = "meshrig-scene";
  vs.append_attribute("name") = options.name.c_str();
  pugi::xml_node mn = vs.append_child("node");
  mn.append_attribute("id") = "meshrig-mesh";
  mn.append_attribute("name") = options.name.c_str();
  mn.append_attribute("type") = "NODE";
  pugi::xml_node ic = mn.append_child("instance_controller");
  ic.append_attribute("url") = ("#" + skin).c_str();
  ic.append_child("skeleton").text().set(("#" + ids[0]).c_str());
  std::vector<pugi::xml_node> jn(J);
  for (int k = 0; k < J; ++k) {
    const Joint& j = skeleton.joints[k];
    jn[k] = (j.parent < 0 ? vs : jn[j.parent]).append_child("node");
    jn[k].append_attribute("id") = ids[k].c_str();
    jn[k].append_attribute("sid") = ids[k].c_str();
    jn[k].append_attribute("name") = j.name.c_str();
    jn[k].append_attribute("type") = "JOINT";
    const Eigen::Vector3d rel = j.parent < 0 ? j.position : Eigen::Vector3d(j.position - skeleton.joints[j.parent].position);
    pugi::xml_node mat = jn[k].append_child("matrix");
    mat.append_attribute("sid") = "transform";
    mat.text().set(translation(rel).c_str());
  }
  // Blender's bone tails (it points bones along +Y otherwise): <extra> after the child
  // nodes, tip = tail - head in world-aligned axes. A joint points at the mean of its
  // children (at its first child when that mean is near the joint), a leaf continues its
  // parent bone by half its length.
  std::vector<std::vector<int>> kids(J);
  for (int k = 1; k < J; ++k) kids[skeleton.joints[k].parent].push_back(k);
  for (int k = 0; k < J; ++k) {
    const Joint& j = skeleton.joints[k];
    Eigen::Vector3d tip = Eigen::Vector3d::Zero();
    if (!kids[k].empty()) {
      double mean_len = 0;
      for (int c : kids[k]) {
        tip += skeleton.joints[c].position - j.position;
        mean_len += (skeleton.joints[c].position - j.position).norm();
      }
      tip /= kids[k].size();
      mean_len /= kids[k].size();
      if (tip.norm() < 0.25 * mean_len) tip = skeleton.joints[kids[k][0]].position - j.position;
    } else if (j.parent >= 0) {
      tip = 0.5 * (j.position - skeleton.joints[j.parent].position);
    }
    if (!(tip.norm() > 0) || !tip.allFinite()) continue;
    pugi::xml_node te = jn[k].append_child("extra").append_child("technique");
    te.append_attribute("profile") = "blender";
    const char* names[3] = {"tip_x", "tip_y", "tip_z"};
    for (int c = 0; c < 3; ++c) {
      pugi::xml_node e = te.append_child(names[c]);
      e.append_attribute("sid") = names[c];
      e.append_attribute("type") = "float";
      std::string num;
      append(num, static_cast<float>(tip(c)));
      e.text().set(trimmed(num).c_str());
    }
  }
  root.append_child("scene").append_child("instance_visual_scene").append_attribute("url") = "#meshrig-scene";

  std::ostringstream out;
  doc.save(out, "  ", pugi::format_indent, pugi::encoding_utf8);
  return payloads.splice(out.str());
}

}  // namespace meshrig
