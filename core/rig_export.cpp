#include "core/rig_export.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <set>

#include "core/error.h"
#if defined(__linux__)
#include <sys/mman.h>
#endif
#include "core/weights.h"

namespace meshrig::rig_export {

void advise_huge_pages(void* p, std::size_t n) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (a + huge - 1) & ~(huge - 1), hi = (a + n) & ~(huge - 1);
  // A hint: errors are ignored.
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)n;
#endif
}

void check(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& w) {
  validate_skeleton(skeleton);
  const auto bad = [](const std::string& m) { throw Error(ErrorCode::internal, "export: " + m); };
  const Eigen::Index n = mesh.input_V.rows();
  if (mesh.input_V.cols() != 3 || mesh.input_F.cols() != 3) bad("the mesh matrices are not #x3");
  if (mesh.input_F.rows() == 0) bad("the mesh has no faces");
  if (mesh.input_F.size() && (mesh.input_F.minCoeff() < 0 || mesh.input_F.maxCoeff() >= n))
    bad("a face index is out of range");
  if (w.joints.rows() != n || w.values.rows() != n)
    bad("the weights have " + std::to_string(w.values.rows()) + " rows for " + std::to_string(n) +
        " input vertices");
  if (w.joints.cols() != w.values.cols() || w.values.cols() < 1 || w.values.cols() > 8)
    bad("the weights have a bad number of influences");
  const int J = static_cast<int>(skeleton.joints.size());
  if (w.joints.size() && (w.joints.minCoeff() < 0 || w.joints.maxCoeff() >= J))
    bad("a weight names a joint that does not exist");
  if (!w.values.allFinite() || (w.values.size() && w.values.minCoeff() < 0))
    bad("a weight is negative or not finite");
}

Eigen::MatrixXd input_normals(const Mesh& mesh) {
  const Eigen::MatrixXd N = vertex_normals(mesh.V, mesh.F);
  Eigen::MatrixXd out(mesh.input_V.rows(), 3);
  for (Eigen::Index i = 0; i < out.rows(); ++i) {
    const int w = i < mesh.input_to_welded.size() ? mesh.input_to_welded(i) : -1;
    if (w >= 0 && w < N.rows()) out.row(i) = N.row(w);
    else out.row(i) << 0, 0, 1;
  }
  return out;
}

std::vector<std::string> joint_ids(const Skeleton& skeleton, const std::vector<std::string>& reserved) {
  std::set<std::string> used(reserved.begin(), reserved.end());
  std::vector<std::string> ids;
  for (const Joint& j : skeleton.joints) {
    std::string id;
    for (unsigned char c : j.name)
      id.push_back((std::isalnum(c) || c == '_' || c == '.' || c == '-') && c < 128 ? char(c) : '_');
    if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0])) || id[0] == '.' || id[0] == '-')
      id = "_" + id;
    std::string unique = id;
    for (int k = 2; used.count(unique); ++k) unique = id + "_" + std::to_string(k);
    used.insert(unique);
    ids.push_back(unique);
  }
  return ids;
}

}  // namespace meshrig::rig_export
