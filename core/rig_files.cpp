// All of a rig's files at once, using both cores.
#include <future>

#include "core/exports.h"
#include "core/rig_export.h"

namespace meshrig {

ExportGeometry prepare_export_geometry(const Mesh& mesh) {
  rig_export::check_mesh(mesh);
  ExportGeometry g;
  g.normals = rig_export::input_normals(mesh);
  g.positions = rig_export::collada_positions(mesh);
  g.normals_text = rig_export::collada_normals(g.normals);
  g.triangles = rig_export::collada_triangles(mesh);
  return g;
}

RigFiles write_rig_files(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& weights,
                         const ExportOptions& options, RigOutputs which, ExportGeometry* geometry) {
  RigFiles out;
  std::future<std::string> dae;
  // COLLADA moves only the texts out of geometry; GLB reads only its normals.
  if (which.dae)
    dae = std::async(std::launch::async,
                     [&] { return rig_export::collada(mesh, skeleton, weights, options, geometry); });
  if (which.glb)
    out.glb = rig_export::glb(mesh, skeleton, weights, options, geometry ? &geometry->normals : nullptr);
  if (which.json) out.json = write_skeleton_json(mesh, skeleton, weights.joints.size() ? &weights : nullptr);
  if (dae.valid()) out.dae = dae.get();
  return out;
}

}  // namespace meshrig
