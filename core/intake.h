// Mesh intake: read OBJ/OFF/PLY/STL (ASCII and binary) from a file or bytes,
// triangulate, weld, clean, and diagnose.
#pragma once
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"

namespace meshrig {

enum class MeshFormat { automatic, obj, off, ply, stl };

// "obj"/"off"/"ply"/"stl" (case-insensitive, also a file name's extension) -> format;
// throws Error(unsupported_format) for anything else.
MeshFormat parse_format(std::string_view name);
const char* to_string(MeshFormat f);

struct ReadOptions {
  MeshFormat format = MeshFormat::automatic;  // automatic: extension of `name`, else sniffed
  std::size_t max_bytes = 256ull << 20;       // larger input -> too_large
  std::size_t max_vertices = 2'000'000;       // more input vertices -> too_large
  std::size_t max_faces = 8'000'000;          // more triangles -> too_large
  // 0: holes stay open (require_riggable refuses them). Else, after cleanup, holes of at
  // most this many boundary edges are filled (core/fill_holes.h), 3..1000; the counts go
  // into IntakeReport. New vertices and faces are appended to Mesh::V and Mesh::F only.
  int fill_holes = 0;
};

// What cleanup did, in counts.
struct IntakeReport {
  MeshFormat format = MeshFormat::automatic;  // the format actually read
  std::size_t input_vertices = 0;             // as in the file
  std::size_t input_faces = 0;                // polygons as in the file
  std::size_t triangles = 0;                  // after triangulation, before cleanup
  std::size_t polygons_triangulated = 0;      // faces with more than 3 corners
  std::size_t degenerate_faces_dropped = 0;   // zero-area or repeated-index triangles
  std::size_t unreferenced_vertices_dropped = 0;
  std::size_t vertices_welded = 0;            // input vertices merged into another
  // Hole filling (ReadOptions::fill_holes; all 0 when it is off).
  int fill_max_edges = 0;                     // the limit used
  std::size_t holes_filled = 0, hole_edges_filled = 0;
  std::size_t holes_left = 0, hole_edges_left = 0;  // too large or not a simple loop
  std::size_t fill_vertices_added = 0, fill_faces_added = 0;
};

// Reads a mesh. `name` is a file name (its extension picks the format when
// options.format is automatic). Throws Error with a specific code on bad input.
Mesh read_mesh_file(const std::string& path, const ReadOptions& options = {},
                    IntakeReport* report = nullptr);
Mesh read_mesh_buffer(std::string_view bytes, const std::string& name,
                      const ReadOptions& options = {}, IntakeReport* report = nullptr);

struct Diagnostics {
  IntakeReport intake;
  std::size_t vertices = 0;  // welded
  std::size_t faces = 0;     // welded triangles
  std::size_t components = 0;
  std::size_t boundary_edges = 0;
  std::size_t boundary_loops = 0;
  std::size_t non_manifold_edges = 0;     // edges with more than two faces
  std::size_t non_manifold_vertices = 0;  // vertices whose faces form more than one fan
  bool orientation_consistent = true;
  std::size_t inconsistent_edges = 0;     // two-face edges whose faces disagree on orientation
  std::vector<std::size_t> component_faces;  // faces per component, in component order
  // Per component, in order of each component's smallest welded vertex: the genus
  // (from V - E + F) if it is closed and manifold, else -1.
  std::vector<int> genus;
  std::array<double, 3> bbox_min{0, 0, 0}, bbox_max{0, 0, 0};
  bool closed_manifold() const {
    return boundary_edges == 0 && non_manifold_edges == 0 && non_manifold_vertices == 0;
  }
};

// What ReadOptions::fill_holes does after reading: fills the holes of at most max_edges
// boundary edges (3..1000, core/fill_holes.h) and records the counts in report. For callers
// that want progress and cancellation (stage "fill_holes"): read with fill_holes = 0, then
// call this.
void fill_mesh_holes(Mesh& mesh, int max_edges, IntakeReport& report,
                     const Progress& progress = {});

// Boundary loops are the connected pieces of the boundary edges (two holes that
// touch at a vertex count as one).
Diagnostics diagnose(const Mesh& mesh, const IntakeReport& report = {});

// Throws the intake's typed error with the numbers if the skeleton method cannot
// take this mesh, checked in this order: empty_mesh, open_mesh, non_manifold,
// multiple_components. Inconsistent orientation is reported, not rejected.
void require_riggable(const Diagnostics& d);

}  // namespace meshrig
