// Mesh diagnostics (components, boundary, manifoldness, orientation, genus)
// and the riggability check built on them.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>

#include "core/edge_sides.h"
#include "core/union_find.h"
#include "core/error.h"
#include "core/intake.h"

namespace meshrig {

Diagnostics diagnose(const Mesh& mesh, const IntakeReport& report) {
  Diagnostics d;
  d.intake = report;
  const auto nv = static_cast<std::size_t>(mesh.V.rows());
  const auto nf = static_cast<std::size_t>(mesh.F.rows());
  d.vertices = nv;
  d.faces = nf;
  if (nv > 0) {
    for (int k = 0; k < 3; ++k) {
      d.bbox_min[k] = mesh.V.col(k).minCoeff();
      d.bbox_max[k] = mesh.V.col(k).maxCoeff();
    }
  }
  if (nf == 0) {
    d.components = 0;
    return d;
  }
  const auto& F = mesh.F;

  // Vertex components (through shared faces).
  UnionFind vc(nv);
  std::vector<char> used(nv, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto i = static_cast<Eigen::Index>(f);
    vc.unite(F(i, 0), F(i, 1));
    vc.unite(F(i, 0), F(i, 2));
    used[F(i, 0)] = used[F(i, 1)] = used[F(i, 2)] = 1;
  }
  // Components numbered by their smallest vertex.
  std::vector<std::int32_t> comp_of_root(nv, -1);
  std::vector<std::int32_t> comp(nv, -1);
  std::size_t nc = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    std::int32_t r = vc.find(static_cast<std::int32_t>(v));
    if (comp_of_root[r] < 0) comp_of_root[r] = static_cast<std::int32_t>(nc++);
    comp[v] = comp_of_root[r];
  }
  d.components = nc;

  // Edges: triangle sides grouped by their two ends.
  std::vector<std::int32_t> ids(3 * nf);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ids[3 * f + k] = F(static_cast<Eigen::Index>(f), k);
  const std::vector<intake::Side> sides = intake::sorted_sides(ids, nv);

  // Corner fans: two faces sharing an edge join their corners at both ends.
  UnionFind corners(3 * nf);
  auto forward = [](const intake::Side& s) {  // the side runs lo -> hi in its face
    return s.c_hi == s.c_lo - s.c_lo % 3 + (s.c_lo % 3 + 1) % 3;
  };
  std::vector<std::size_t> comp_edges(nc, 0), comp_faces(nc, 0), comp_vertices(nc, 0);
  std::vector<char> comp_open(nc, 0), comp_bad(nc, 0);
  UnionFind boundary(nv);
  std::vector<char> on_boundary(nv, 0);
  for (std::size_t s = 0; s < sides.size();) {
    std::size_t e = s + 1;
    while (e < sides.size() && sides[e].lo == sides[s].lo && sides[e].hi == sides[s].hi) ++e;
    const std::size_t k = e - s;
    const std::int32_t c = comp[sides[s].lo];
    ++comp_edges[c];
    if (k == 1) {
      ++d.boundary_edges;
      comp_open[c] = 1;
      boundary.unite(sides[s].lo, sides[s].hi);
      on_boundary[sides[s].lo] = on_boundary[sides[s].hi] = 1;
    } else if (k > 2) {
      ++d.non_manifold_edges;
      comp_bad[c] = 1;
    } else if (forward(sides[s]) == forward(sides[s + 1])) {
      ++d.inconsistent_edges;
    }
    for (std::size_t t = s + 1; t < e; ++t) {
      corners.unite(sides[s].c_lo, sides[t].c_lo);
      corners.unite(sides[s].c_hi, sides[t].c_hi);
    }
    s = e;
  }
  d.orientation_consistent = d.inconsistent_edges == 0;

  // A vertex is non-manifold when its corners form more than one fan.
  std::vector<std::int32_t> fan(nv, -1);
  std::vector<char> pinched(nv, 0);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      std::int32_t v = F(static_cast<Eigen::Index>(f), k);
      std::int32_t r = corners.find(static_cast<std::int32_t>(3 * f + k));
      if (fan[v] < 0)
        fan[v] = r;
      else if (fan[v] != r)
        pinched[v] = 1;
    }
  for (std::size_t v = 0; v < nv; ++v)
    if (pinched[v]) {
      ++d.non_manifold_vertices;
      comp_bad[comp[v]] = 1;
    }

  // Boundary loops: connected pieces of the boundary edges.
  for (std::size_t v = 0; v < nv; ++v)
    if (on_boundary[v] &&
        boundary.find(static_cast<std::int32_t>(v)) == static_cast<std::int32_t>(v))
      ++d.boundary_loops;

  for (std::size_t v = 0; v < nv; ++v)
    if (used[v]) ++comp_vertices[comp[v]];
  for (std::size_t f = 0; f < nf; ++f) ++comp_faces[comp[F(static_cast<Eigen::Index>(f), 0)]];
  d.genus.assign(nc, -1);
  d.component_faces.assign(comp_faces.begin(), comp_faces.end());
  for (std::size_t c = 0; c < nc; ++c) {
    if (comp_open[c] || comp_bad[c]) continue;
    long long chi = static_cast<long long>(comp_vertices[c]) -
                    static_cast<long long>(comp_edges[c]) + static_cast<long long>(comp_faces[c]);
    if (chi <= 2 && chi % 2 == 0) d.genus[c] = static_cast<int>((2 - chi) / 2);
  }
  return d;
}

void require_riggable(const Diagnostics& d) {
  auto n = [](std::size_t x, const char* one, const char* many) {
    return std::to_string(x) + " " + (x == 1 ? one : many);
  };
  if (d.faces == 0 || d.vertices == 0)
    throw Error(ErrorCode::empty_mesh, "mesh has no faces; the skeleton needs a closed surface");
  if (d.boundary_edges > 0) {
    std::string also;
    if (d.non_manifold_edges > 0)
      also += "; " + n(d.non_manifold_edges, "non-manifold edge", "non-manifold edges");
    if (d.non_manifold_vertices > 0)
      also += "; " + n(d.non_manifold_vertices, "non-manifold vertex", "non-manifold vertices");
    const int limit = d.intake.fill_max_edges;
    const std::string repair =
        limit == 0 ? "; fill holes with --fill-holes[=N] (API option fill_holes)"
                   : "; holes of more than " + std::to_string(limit) +
                         " edges stay open (raise --fill-holes=N / fill_holes), and so do holes "
                         "whose faces around them are not consistently oriented";
    throw Error(ErrorCode::open_mesh, "mesh has " + n(d.boundary_loops, "hole", "holes") + " (" +
                                          n(d.boundary_edges, "boundary edge", "boundary edges") +
                                          also + ")" + (limit ? " left after filling" : "") +
                                          "; the skeleton needs a closed surface" + repair);
  }
  if (d.non_manifold_edges > 0 || d.non_manifold_vertices > 0)
    throw Error(ErrorCode::non_manifold,
                "mesh is non-manifold (" + n(d.non_manifold_edges, "edge", "edges") +
                    " with more than two faces, " +
                    n(d.non_manifold_vertices, "vertex", "vertices") +
                    " joining separate fans); the skeleton needs a manifold surface");
  if (d.components > 1) {
    std::string sizes;
    for (std::size_t i = 0; i < d.component_faces.size() && i < 8; ++i)
      sizes += (i ? ", " : "") + std::to_string(d.component_faces[i]);
    if (d.component_faces.size() > 8) sizes += ", ...";
    throw Error(ErrorCode::multiple_components, "mesh has " + std::to_string(d.components) +
                                                    " connected components (faces: " + sizes +
                                                    "); the skeleton needs one connected surface");
  }
}

}  // namespace meshrig
