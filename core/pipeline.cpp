// rig_mesh: the skeleton stages in order (decimation, contraction, surgery, refinement,
// joint tree, weights), each timed.
#include "core/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "core/contraction.h"
#include "core/decimate.h"
#include "core/error.h"
#include "core/fit.h"
#include "core/geodesic_tips.h"
#include "core/joint_tree.h"
#include "core/refinement.h"
#include "core/remesh.h"
#include "core/surgery.h"
#include "core/weights.h"
#include "core/winding_number.h"

namespace meshrig {

void validate(const RigOptions& o) {
  auto bad = [](const std::string& what) { throw Error(ErrorCode::invalid_options, what); };
  if (!(o.detail >= 0.0 && o.detail <= 1.0)) bad("detail must be in 0..1");
  if (o.max_joints < 0 || o.max_joints > 10000) bad("max_joints must be 0 (no cap) or 1..10000");
  if (o.max_influences < 1 || o.max_influences > 8) bad("max_influences must be in 1..8");
  if (o.proxy_vertices < 500 || o.proxy_vertices > 50000)
    bad("proxy_vertices must be in 500..50000");
  validate(o.fit);
}

std::string extraction_name(const std::string& mode) {
  if (mode == "stable") return mode;
  if (mode == "qem" || mode == "default") return "qem";
  throw Error(ErrorCode::invalid_options,
              "extraction must be \"stable\" or \"qem\", got \"" + mode + "\"");
}

void set_extraction(RigOptions& o, const std::string& mode) {
  const bool stable = extraction_name(mode) == "stable";
  o.remesh_proxy = stable;
  o.contraction_laplacian =
      stable ? ContractionLaplacian::intrinsic_delaunay : ContractionLaplacian::cotangent;
  o.fine_tips = stable;
  set_fit_mode(o.fit, stable);
}

namespace {

class StageTimer {
 public:
  explicit StageTimer(RigResult& r) : r_(r), t_(std::chrono::steady_clock::now()) {}
  void done(const char* stage) {
    auto now = std::chrono::steady_clock::now();
    r_.stage_seconds.emplace_back(stage, std::chrono::duration<double>(now - t_).count());
    t_ = now;
  }

 private:
  RigResult& r_;
  std::chrono::steady_clock::time_point t_;
};

}  // namespace

RigResult rig_mesh(const Mesh& mesh, const RigOptions& options, const Progress& progress) {
  validate(options);
  if (mesh.V.rows() < 4 || mesh.F.rows() < 4)
    throw Error(ErrorCode::empty_mesh, "the mesh has too few vertices or faces for a skeleton");
  if (!mesh.V.allFinite())
    throw Error(ErrorCode::non_finite, "the mesh has non-finite coordinates");
  RigResult result;
  StageTimer timer(result);

  // Normalized copy: bounding-box centre at the origin, unit diagonal.
  Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  Eigen::RowVector3d centre = 0.5 * (lo + hi);
  double diag = (hi - lo).norm();
  if (!(diag > 0)) throw Error(ErrorCode::empty_mesh, "the mesh has no extent");
  Eigen::MatrixXd V = (mesh.V.rowwise() - centre) / diag;
  // Snapped to a 2^-30 grid: copies that differ only in rounding (a scaled file) become identical.
  const double grid = std::ldexp(1.0, 30);
  V = (V * grid).array().round() / grid;

  Eigen::MatrixXd PV, DV;
  Eigen::MatrixXi PF, DF;
  Eigen::VectorXi to_proxy;
  DecimateOptions dopt;
  dopt.target_vertices = options.proxy_vertices;
  if (options.remesh_proxy) {
    Eigen::VectorXi to_decimated, to_remeshed;
    dopt.target_vertices = 4 * options.proxy_vertices;
    decimate(V, mesh.F, DV, DF, to_decimated, dopt, progress);
    RemeshOptions remesh_opt;
    remesh_opt.target_vertices = options.proxy_vertices;
    remesh_isotropic(DV, DF, PV, PF, to_remeshed, remesh_opt, progress);
    to_proxy.resize(to_decimated.size());
    for (Eigen::Index v = 0; v < to_decimated.size(); ++v)
      to_proxy[v] = to_remeshed[to_decimated[v]];
  } else {
    decimate(V, mesh.F, PV, PF, to_proxy, dopt, progress);
  }
  timer.done("decimation");

  Eigen::MatrixXd C;
  ContractionOptions copt;
  copt.laplacian = options.contraction_laplacian;
  contract(PV, PF, C, copt, progress);
  timer.done("contraction");

  CurveSkeleton curve = connectivity_surgery(C, PF, {}, progress);
  timer.done("surgery");

  progress.report("refinement", 0.0);
  WindingNumber inside(PV, PF);  // inside tests on the proxy
  RefinementOptions ropt;
  ropt.inside = &inside;
  refine_embedding(PV, C, PF, curve, ropt);
  progress.report("refinement", 1.0);
  timer.done("refinement");

  progress.report("joint_tree", 0.0);
  NodeStats stats = node_stats(PV, PF, curve);
  JointTreeOptions jopt;
  jopt.detail = options.detail;
  jopt.max_joints = options.max_joints;
  jopt.inside = &inside;
  Eigen::VectorXi node_joint;
  std::vector<FusedEnd> fused_ends;
  result.skeleton = build_joint_tree(curve, stats, jopt, &node_joint, &fused_ends);
  Eigen::VectorXi proxy_joint(PV.rows());
  for (Eigen::Index v = 0; v < PV.rows(); ++v) proxy_joint[v] = node_joint[curve.vertex_node[v]];
  std::vector<FusedLeaf> fused;
  for (const FusedEnd& e : fused_ends) {
    std::vector<char> walled_node(curve.nodes.rows(), 0);
    for (int x : e.walled_nodes) walled_node[x] = 1;
    FusedLeaf f{e.joint, std::vector<char>(PV.rows(), 0)};
    for (Eigen::Index v = 0; v < PV.rows(); ++v) f.walled[v] = walled_node[curve.vertex_node[v]];
    fused.push_back(std::move(f));
  }
  FitOptions fopt = options.fit;
  fopt.max_joints = options.max_joints;
  fopt.chain_spacing *= chain_spacing_scale(options.detail);
  std::vector<FineTip> fine;
  if (options.remesh_proxy && options.fine_tips && fopt.tip_persistence > 0) {  // else unused
    GeodesicTipsOptions gopt;
    gopt.min_persistence = fopt.tip_persistence;  // V has a unit diagonal
    // The fit's twig rule takes weaker tips too (leaves_to_tips keeps to tip_persistence).
    if (fopt.twig_length > 0)
      gopt.min_persistence = std::min(gopt.min_persistence, fopt.twig_tip_persistence);
    if (fopt.weak_tip_persistence > 0)  // and the weak tips' pull
      gopt.min_persistence = std::min(gopt.min_persistence, fopt.weak_tip_persistence);
    // Marched distances: the twig rule's threshold lies between cow's horns and ears, whose
    // persistence by edge paths differs between the two mirrored sides and the samplings.
    gopt.fast_marching = true;
    for (const GeodesicTip& t : geodesic_tips(DV, DF, gopt))
      fine.push_back({DV.row(t.vertex).transpose(), t.persistence});
  }
  fit_to_mesh(PV, PF, inside, proxy_joint, result.skeleton, fopt, fine, fused);
  if (PV.rows() < V.rows())
    keep_inside_input(V, mesh.F, inside, proxy_joint, result.skeleton, fopt);

  for (auto& j : result.skeleton.joints) j.position = j.position * diag + centre.transpose();
  result.vertex_joint.resize(mesh.input_to_welded.size());
  for (Eigen::Index i = 0; i < mesh.input_to_welded.size(); ++i) {
    int w = mesh.input_to_welded[i];
    result.vertex_joint[i] = w < 0 ? -1 : proxy_joint[to_proxy[w]];
  }
  progress.report("joint_tree", 1.0);
  timer.done("joint_tree");

  if (options.compute_weights) {
    WeightsOptions wopt;
    wopt.max_influences = options.max_influences;
    result.weights = compute_weights(mesh, result.skeleton, wopt, progress);
    timer.done("weights");
  }
  return result;
}

}  // namespace meshrig
