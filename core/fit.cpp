#include "core/fit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/fit_detail.h"
#include "core/point_grid.h"
#include "core/winding_number.h"

namespace meshrig {

namespace fit_detail {

// How far (0..1) from `from` towards `to`, in 32 steps, the first stretch inside the mesh
// by the margin reaches (from itself may be outside; the move never crosses a gap).
double inside_stretch(const Surface& S, const WindingNumber& w, const Eigen::Vector3d& from,
                      const Eigen::Vector3d& to) {
  double f = 0;
  for (int step = 1; step <= 32; ++step) {
    const bool in = deep_inside(w, Eigen::Vector3d(from + (step / 32.0) * (to - from)), S.margin());
    if (in)
      f = step / 32.0;
    else if (f > 0)
      break;
  }
  return f;
}

// Per joint: the area-weighted mean distance of its mesh region (vertex_joint) to it.
std::vector<double> region_radii(const Surface& S, const Eigen::VectorXi& vertex_joint,
                                 const std::vector<Eigen::Vector3d>& pos) {
  const int n = int(pos.size());
  std::vector<double> radius(n, 0.0), area(n, 0.0);
  for (int v = 0; v < S.V.rows(); ++v) {
    const int j = vertex_joint[v];
    if (j < 0 || j >= n) continue;
    area[j] += S.va[v];
    radius[j] += S.va[v] * (S.V.row(v).transpose() - pos[j]).norm();
  }
  for (int j = 0; j < n; ++j) radius[j] = area[j] > 0 ? radius[j] / area[j] : 0.0;
  return radius;
}

std::vector<int> child_counts(const Work& k) {
  std::vector<int> c(k.pos.size(), 0);
  for (size_t j = 0; j < k.pos.size(); ++j)
    if (k.parent[j] >= 0 && !k.gone[j]) ++c[k.parent[j]];
  return c;
}

int outside_samples(const WindingNumber& w, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    int samples, double margin, Eigen::Vector3d* worst) {
  int out = 0, run = 0, best_run = 0;
  for (int k = 1; k < samples; ++k) {
    Eigen::Vector3d q = a + (b - a) * (double(k) / samples);
    if (margin > 0 ? !deep_inside(w, q, margin) : !is_inside(w, q)) {
      ++out;
      ++run;
      if (run > best_run) {
        best_run = run;
        // The middle of the longest outside run so far.
        if (worst) *worst = a + (b - a) * ((k - 0.5 * (run - 1)) / samples);
      }
    } else {
      run = 0;
    }
  }
  return out;
}

void split_bone(const Surface& S, const WindingNumber& w, Work& k, int child, int depth,
                const FitOptions& opt) {
  if (depth <= 0) return;
  if (opt.max_joints > 0 && int(k.pos.size()) >= opt.max_joints) return;
  const int par = k.parent[child];
  Eigen::Vector3d worst = k.pos[child];
  const double margin = opt.sample_margin * S.diag;
  int out = outside_samples(w, k.pos[par], k.pos[child], opt.bone_samples, margin, &worst);
  if (out == 0) return;
  if (out <= opt.split_graze_samples &&  // it only grazes the margin
      outside_samples(w, k.pos[par], k.pos[child], opt.bone_samples, 0, nullptr) == 0)
    return;
  Eigen::Vector3d m;
  if (!S.medial(w, worst, m) || !deep_inside(w, m, S.margin())) return;
  if (opt.split_reach > 0 &&
      (m - worst).norm() > opt.split_reach * (k.pos[child] - k.pos[par]).norm())
    return;
  // Keep the split only if the two halves leave the mesh less (at the same sample density).
  int after = outside_samples(w, k.pos[par], m, opt.bone_samples, margin, nullptr) +
              outside_samples(w, m, k.pos[child], opt.bone_samples, margin, nullptr);
  if (after >= 2 * out) return;
  const int id = k.add(m, par);
  k.parent[child] = id;
  split_bone(S, w, k, id, depth - 1, opt);
  split_bone(S, w, k, child, depth - 1, opt);
}

// The skeleton of k without the joints flagged in `merged`: their children and mesh regions
// go to the nearest kept ancestor; ordered and named (order_and_name), vertex_joint renumbered.
Skeleton collapse_merged(const Work& k, const std::vector<char>& merged,
                         Eigen::VectorXi& vertex_joint) {
  const int n = int(k.pos.size());
  auto kept = [&](int j) {
    while (merged[j]) j = k.parent[j];
    return j;
  };
  std::vector<int> compact(n, -1);
  Skeleton out;
  for (int j = 0; j < n; ++j)
    if (!merged[j]) compact[j] = int(out.joints.size()), out.joints.push_back(Joint{});
  for (int j = 0; j < n; ++j) {
    if (merged[j]) continue;
    Joint& J = out.joints[compact[j]];
    J.parent = k.parent[j] < 0 ? -1 : compact[kept(k.parent[j])];
    J.position = k.pos[j];
  }
  const std::vector<int> new_index = order_and_name(out);
  for (Eigen::Index v = 0; v < vertex_joint.size(); ++v)
    if (vertex_joint[v] >= 0) vertex_joint[v] = new_index[compact[kept(vertex_joint[v])]];
  return out;
}

}  // namespace fit_detail

using namespace fit_detail;

std::vector<int> order_and_name(Skeleton& s) {
  const int n = int(s.joints.size());
  std::vector<std::vector<int>> children(n);
  int root = 0;
  for (int j = 0; j < n; ++j) {
    if (s.joints[j].parent >= 0)
      children[s.joints[j].parent].push_back(j);
    else
      root = j;
  }
  // Subtree bone length, for the order of branches.
  std::vector<double> subtree(n, 0.0);
  {
    std::vector<int> order = {root};
    for (size_t i = 0; i < order.size(); ++i)
      for (int c : children[order[i]]) order.push_back(c);
    for (auto it = order.rbegin(); it != order.rend(); ++it)
      for (int c : children[*it])
        subtree[*it] += subtree[c] + (s.joints[c].position - s.joints[*it].position).norm();
  }
  auto key = [&](int j) { return int(children[j].size()) != 1 || j == root; };
  std::vector<int> new_index(n, -1), order = {root};
  std::vector<std::string> names(n);
  names[root] = "root";
  new_index[root] = 0;
  std::queue<int> keys;
  keys.push(root);
  int b = 0;
  while (!keys.empty()) {
    int q = keys.front();
    keys.pop();
    std::vector<int> kids = children[q];
    std::stable_sort(kids.begin(), kids.end(), [&](int x, int y) {
      double sx = subtree[x] + (s.joints[x].position - s.joints[q].position).norm();
      double sy = subtree[y] + (s.joints[y].position - s.joints[q].position).norm();
      return sx > sy;
    });
    for (int c : kids) {
      ++b;
      int i = c, kk = 0;
      while (true) {
        ++kk;
        new_index[i] = int(order.size());
        order.push_back(i);
        names[i] = "limb_" + std::to_string(b) + "_" +
                   (children[i].empty() ? std::string("end") : std::to_string(kk));
        if (key(i)) break;
        i = children[i][0];
      }
      keys.push(i);
    }
  }
  Skeleton out;
  for (int j : order) {
    Joint J = s.joints[j];
    J.name = names[j];
    J.parent = J.parent < 0 ? -1 : new_index[J.parent];
    out.joints.push_back(J);
  }
  s = out;
  return new_index;
}

void validate(const FitOptions& o) {
  auto bad = [](const std::string& what) { throw Error(ErrorCode::invalid_options, what); };
  if (!(o.chain_spacing == 0 || (o.chain_spacing >= 0.01 && o.chain_spacing <= 1)))
    bad("chain_spacing must be 0 (off) or in 0.01..1");
  if (!(o.chain_top_gap >= 0 && o.chain_top_gap <= 1)) bad("chain_top_gap must be in 0..1");
  if (!(o.tip_plateau == 0 || (o.tip_plateau >= 0.001 && o.tip_plateau <= 0.1)))
    bad("tip_plateau must be 0 (off) or in 0.001..0.1");
  if (!(o.inner_end_gap >= 0 && o.inner_end_gap <= 1)) bad("inner_end_gap must be in 0..1");
  if (!(o.junction_merge_radii == 0 ||
        (o.junction_merge_radii >= 0.1 && o.junction_merge_radii <= 5)))
    bad("junction_merge_radii must be 0 (off) or in 0.1..5");
  if (!(o.junction_saddle_width == 0 ||
        (o.junction_saddle_width >= 0.001 && o.junction_saddle_width <= 0.1)))
    bad("junction_saddle_width must be 0 (off) or in 0.001..0.1");
  if (!(o.chain_top_anchor >= 0 && o.chain_top_anchor <= 2))
    bad("chain_top_anchor must be in 0..2");
  if (!(o.split_reach == 0 || (o.split_reach >= 0.1 && o.split_reach <= 10)))
    bad("split_reach must be 0 (off) or in 0.1..10");
  if (!(o.min_bone >= 0.0001 && o.min_bone <= 0.05)) bad("min_bone must be in 0.0001..0.05");
  if (!(o.medial_reach == 0 || (o.medial_reach >= 0.01 && o.medial_reach <= 1)))
    bad("medial_reach must be 0 (off) or in 0.01..1");
  if (!(o.junction_leaf_tie >= 0 && o.junction_leaf_tie <= 0.5))
    bad("junction_leaf_tie must be in 0..0.5");
  if (!(o.chain_cut_radii == 0 || (o.chain_cut_radii >= 1 && o.chain_cut_radii <= 100)))
    bad("chain_cut_radii must be 0 (off) or in 1..100");
  if (o.chain_cut_radii > 0 && !o.chain_fast_marching)
    bad("chain_cut_radii needs chain_fast_marching");
  if (!(o.inner_section_reach == 0 ||
        (o.inner_section_reach >= 0.01 && o.inner_section_reach <= 1)))
    bad("inner_section_reach must be 0 (off) or in 0.01..1");
  if (!(o.twig_length == 0 || (o.twig_length >= 0.01 && o.twig_length <= 1)))
    bad("twig_length must be 0 (off) or in 0.01..1");
  if (!(o.twig_tip_persistence >= 0.001 && o.twig_tip_persistence <= 1))
    bad("twig_tip_persistence must be in 0.001..1");
  if (!(o.twig_tip_reach >= 0.001 && o.twig_tip_reach <= 1))
    bad("twig_tip_reach must be in 0.001..1");
  if (!(o.flat_cut_span == 0 || (o.flat_cut_span >= 0.1 && o.flat_cut_span <= 10)))
    bad("flat_cut_span must be 0 (off) or in 0.1..10");
  if (!(o.flat_cut_normal_dot >= 0.5 && o.flat_cut_normal_dot <= 0.999))
    bad("flat_cut_normal_dot must be in 0.5..0.999");
  if (!(o.flat_cut_rms >= 0.001 && o.flat_cut_rms <= 0.5))
    bad("flat_cut_rms must be in 0.001..0.5");
  if (!(o.flat_cut_min_radius >= 0 && o.flat_cut_min_radius <= 1))
    bad("flat_cut_min_radius must be in 0..1");
  if (!(o.junction_patch_area == 0 ||
        (o.junction_patch_area >= 0.001 && o.junction_patch_area <= 1)))
    bad("junction_patch_area must be 0 (off) or in 0.001..1");
  if (!(o.weak_tip_persistence == 0 ||
        (o.weak_tip_persistence >= 0.001 && o.weak_tip_persistence <= 1)))
    bad("weak_tip_persistence must be 0 (off) or in 0.001..1");
  if (!(o.weak_tip_reach >= 0.001 && o.weak_tip_reach <= 1))
    bad("weak_tip_reach must be in 0.001..1");
  if (!(o.weak_tip_cover >= 0 && o.weak_tip_cover <= 1)) bad("weak_tip_cover must be in 0..1");
  if (!(o.junction_straight_tie >= 0 && o.junction_straight_tie <= 1))
    bad("junction_straight_tie must be in 0..1");
  if (!(o.split_graze_samples >= 0 && o.split_graze_samples <= o.bone_samples))
    bad("split_graze_samples must be in 0..bone_samples");
}

void fit_to_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const WindingNumber& inside,
                 Eigen::VectorXi& vertex_joint, Skeleton& s, const FitOptions& opt,
                 const std::vector<FineTip>& fine_tips, const std::vector<FusedLeaf>& fused) {
  if (s.joints.size() < 2) return;
  Surface S(V, F);
  S.margin_diagonals = opt.margin;
  Work k;
  for (const auto& j : s.joints) k.add(j.position, j.parent);
  extend_leaves(S, inside, vertex_joint, k, opt);
  const EdgeGraph graph = edge_graph(V, F);
  leaves_to_tips(S, graph, inside, vertex_joint, k, opt, fine_tips);
  drop_twigs(S, graph, k, opt, fine_tips, fused);
  leaves_to_weak_tips(S, graph, inside, k, opt, fine_tips, fused);
  merge_junctions(S, vertex_joint, k, opt);
  DistanceFields fields(graph);  // from the leaves
  junction_saddles(S, fields, inside, k, opt);
  // Again from there: junctions the saddles brought together (two 3-way joints of one
  // shoulder) merge, and the lengths that pick each branch's leaves run between saddles.
  merge_junctions(S, vertex_joint, k, opt);
  junction_saddles(S, fields, inside, k, opt);
  const bool march = opt.chain_fast_marching;
  DistanceFields marched(graph, march ? &V : nullptr, march ? &F : nullptr);
  band_chains(S, march ? marched : fields, inside, vertex_joint, k, opt, fused);
  resample_inner(S, F, inside, k, opt);
  const std::vector<int> nchild = child_counts(k);
  for (size_t j = 0; j < k.pos.size(); ++j) {
    Eigen::Vector3d m;
    if (deep_inside(inside, k.pos[j], S.margin())) continue;
    // To the chord's middle when that is near (a joint's own cross-section); a leaf, or a
    // joint whose chord runs along a limb (from a sole, a crotch), only steps in.
    Eigen::Vector3d mid;
    const bool has_mid = S.medial(inside, k.pos[j], mid);
    const bool near = has_mid && (!(opt.medial_reach > 0) ||
                                  (mid - k.pos[j]).norm() <= opt.medial_reach * S.diag);
    if (nchild[j] != 0 && near)
      k.pos[j] = mid;
    else if (S.nudge_in(inside, k.pos[j], m))
      k.pos[j] = m;
    else if (has_mid)
      k.pos[j] = mid;
  }
  const int before = int(k.pos.size());
  for (int j = 0; j < before; ++j)
    if (k.parent[j] >= 0 && !k.gone[j]) split_bone(S, inside, k, j, opt.max_split_depth, opt);
  // Joints on (or next to) their parent merge into it: their children and mesh regions
  // go to the nearest kept ancestor.
  const int n = int(k.pos.size());
  std::vector<char> merged(n, 0);
  for (int j = 0; j < n; ++j)
    merged[j] = k.parent[j] >= 0 &&
                (k.gone[j] || (k.pos[j] - k.pos[k.parent[j]]).norm() < opt.min_bone * S.diag);
  s = collapse_merged(k, merged, vertex_joint);
}

namespace {

// The input surface as seen from a point: its nearest vertex (uniform grid) and that
// vertex's area-weighted normal; depth > 0 below the surface.
class InputSurface {
 public:
  InputSurface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F)
      : V_(V), grid_(V, cell_size(V)), N_(Eigen::MatrixXd::Zero(V.rows(), 3)) {
    for (int f = 0; f < F.rows(); ++f) {
      Eigen::Vector3d x = V.row(F(f, 0)), y = V.row(F(f, 1)), z = V.row(F(f, 2));
      Eigen::RowVector3d n = (y - x).cross(z - x).transpose();
      for (int c = 0; c < 3; ++c) N_.row(F(f, c)) += n;
    }
  }
  // Signed depth of p below the surface at its nearest vertex; its normal in n.
  double depth(const Eigen::Vector3d& p, Eigen::Vector3d& n) const {
    const int best = grid_.nearest(p, [](int) { return true; });
    n = N_.row(best).transpose();
    if (n.norm() > 0) n.normalize();
    return (V_.row(best).transpose() - p).dot(n);
  }

 private:
  // About four vertices per cell along the bounding box's longest side, cubed.
  static double cell_size(const Eigen::MatrixXd& V) {
    const double ext = (V.colwise().maxCoeff() - V.colwise().minCoeff()).maxCoeff();
    return std::max(ext / std::max(1.0, std::cbrt(double(V.rows()) / 4.0)), 1e-12);
  }
  const Eigen::MatrixXd& V_;
  PointGrid grid_;
  Eigen::MatrixXd N_;
};

// Samples of bone a -> b below `min_depth`; the shallowest of them in worst.
int shallow_samples(const InputSurface& S, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    int samples, double min_depth, Eigen::Vector3d* worst,
                    Eigen::Vector3d* worst_normal, double* worst_depth) {
  int out = 0;
  double low = std::numeric_limits<double>::infinity();
  for (int k = 1; k < samples; ++k) {
    Eigen::Vector3d q = a + (b - a) * (double(k) / samples), n;
    double d = S.depth(q, n);
    if (d >= min_depth) continue;
    ++out;
    if (d < low) {
      low = d;
      if (worst) *worst = q, *worst_normal = n, *worst_depth = d;
    }
  }
  return out;
}

}  // namespace

int keep_inside_input(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                      const WindingNumber& inside, Eigen::VectorXi& vertex_joint, Skeleton& s,
                      const FitOptions& opt) {
  const int nj = int(s.joints.size());
  if (nj == 0 || V.rows() == 0) return 0;
  const double diag = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const double m = opt.input_margin * diag;
  const InputSurface S(V, F);
  int moved = 0;
  for (auto& J : s.joints) {
    Eigen::Vector3d n;
    const double depth = S.depth(J.position, n);
    if (depth >= m || !(n.norm() > 0)) continue;
    const Eigen::Vector3d q = J.position - (m - depth) * n;
    if (!is_inside(inside, q)) continue;
    J.position = q;
    ++moved;
  }
  // Bones that leave the input get a joint at their shallowest sample, pushed in to the
  // margin, when that reduces the outside samples (as split_bone does on the proxy).
  Work k;
  for (const auto& J : s.joints) k.add(J.position, J.parent);
  std::function<void(int, int)> split = [&](int child, int depth) {
    if (depth <= 0 || (opt.max_joints > 0 && int(k.pos.size()) >= opt.max_joints)) return;
    const int par = k.parent[child];
    Eigen::Vector3d worst, wn;
    double wd = 0;
    int out = shallow_samples(S, k.pos[par], k.pos[child], opt.bone_samples, 0.0, &worst, &wn, &wd);
    // Only bones just outside: what the proxy's fit missed, not a cut across a gap (the
    // nearest vertex may then lie on another part).
    if (out == 0 || !(wn.norm() > 0) || wd < -opt.margin * diag) return;
    const Eigen::Vector3d q = worst - (m - wd) * wn;
    const double min_bone = opt.min_bone * diag;
    if (!is_inside(inside, q) || (q - k.pos[par]).norm() < min_bone ||
        (q - k.pos[child]).norm() < min_bone)
      return;
    int after =
        shallow_samples(S, k.pos[par], q, opt.bone_samples, 0.0, nullptr, nullptr, nullptr) +
        shallow_samples(S, q, k.pos[child], opt.bone_samples, 0.0, nullptr, nullptr, nullptr);
    if (after >= 2 * out) return;
    const int id = k.add(q, par);
    k.parent[child] = id;
    ++moved;
    split(id, depth - 1);
    split(child, depth - 1);
  };
  for (int j = 0; j < nj; ++j)
    if (k.parent[j] >= 0) split(j, opt.max_split_depth);
  // An end bone mostly outside the input (a leaf placed in a part of the proxy the input
  // does not have, such as a flattened tail) merges into its parent.
  const int n = int(k.pos.size());
  std::vector<char> dropped(n, 0);
  bool any_dropped = false;
  const std::vector<int> nchild = child_counts(k);
  for (int j = 0, kept = n; j < n; ++j) {
    if (k.parent[j] < 0 || nchild[j] != 0 || kept <= 2) continue;
    const int out = shallow_samples(S, k.pos[k.parent[j]], k.pos[j], opt.bone_samples, 0.0, nullptr,
                                    nullptr, nullptr);
    if (2 * out > opt.bone_samples - 1) dropped[j] = 1, any_dropped = true, --kept, ++moved;
  }
  if (n == nj && !any_dropped) {
    for (int j = 0; j < nj; ++j) s.joints[j].position = k.pos[j];
    return moved;
  }
  s = collapse_merged(k, dropped, vertex_joint);
  return moved;
}

}  // namespace meshrig
