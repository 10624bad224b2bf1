// Writers for the rig: skeleton JSON (v1), COLLADA 1.5.0, glTF 2.0 binary.
// Each returns the file's bytes; the mesh is written with input vertices, in input order.
#pragma once
#include <string>
#include <string_view>

#include "core/mesh.h"
#include "core/skeleton.h"

namespace meshrig {

enum class UpAxis { y, z };

struct ExportOptions {
  UpAxis up_axis = UpAxis::y;     // the mesh's up axis: COLLADA asset/up_axis; glTF (always
                                  // +Y up) gets Z-up data rotated, (x, y, z) -> (x, z, -y)
  std::string name = "mesh";      // mesh/object name in the files
  // COLLADA asset created/modified (xs:dateTime). Fixed by default so that the same
  // input gives the same bytes; callers that want the real time pass it.
  std::string timestamp = "2000-01-01T00:00:00Z";
};

// Skeleton JSON version 1 (see README). `weights` may be null (no "weights" field).
std::string write_skeleton_json(const Mesh& mesh, const Skeleton& skeleton,
                                const SkinWeights* weights);
// Parses and validates a skeleton JSON (one tree, finite positions, unique names);
// throws Error(invalid_skeleton) with the reason. Extra fields are ignored.
Skeleton read_skeleton_json(std::string_view json);

// The rig as files (both throw Error(invalid_skeleton) for a bad skeleton and
// Error(internal) for weights that do not match the mesh or skeleton):
// COLLADA 1.5.0 in the form that Blender, Assimp and three.js load (see README):
// the triangulated input mesh with normals, a skin controller, JOINT nodes whose
// matrices are translations relative to the parent (world-aligned axes).
std::string write_collada(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& weights,
                          const ExportOptions& options = {});
// glTF 2.0 binary: POSITION/NORMAL/JOINTS_n/WEIGHTS_n, indices, one skin with
// inverseBindMatrices, joint nodes with translations relative to the parent.
std::string write_glb(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& weights,
                      const ExportOptions& options = {});

// Which files write_rig_files builds.
struct RigOutputs {
  bool json = true, dae = true, glb = true;
};
// The bytes of the chosen files ("" for the others), COLLADA (the largest) built on its own
// thread while GLB and skeleton JSON are built; the same bytes as the single writers. The
// skeleton JSON carries the weights unless there are none. Throws as those writers do.
struct RigFiles {
  std::string json, dae, glb;
};
RigFiles write_rig_files(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& weights,
                         const ExportOptions& options = {}, RigOutputs which = {});

}  // namespace meshrig
