// All of a rig's files at once, using both cores.
#include <future>

#include "core/exports.h"

namespace meshrig {

RigFiles write_rig_files(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& weights,
                         const ExportOptions& options, RigOutputs which) {
  RigFiles out;
  std::future<std::string> dae;
  if (which.dae)
    dae = std::async(std::launch::async, [&] { return write_collada(mesh, skeleton, weights, options); });
  if (which.glb) out.glb = write_glb(mesh, skeleton, weights, options);
  if (which.json) out.json = write_skeleton_json(mesh, skeleton, weights.joints.size() ? &weights : nullptr);
  if (dae.valid()) out.dae = dae.get();
  return out;
}

}  // namespace meshrig
