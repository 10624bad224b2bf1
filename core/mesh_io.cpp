// Intake entry points: format names, sniffing, reading a file or a buffer.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "core/binary_io.h"
#include "core/fill_holes.h"
#include "core/intake.h"
#include "core/intake_detail.h"

namespace meshrig {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

// The extension of a file name, lower case, without the dot; empty if none.
std::string extension(const std::string& name) {
  auto slash = name.find_last_of("/\\");
  auto dot = name.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(std::string_view(name).substr(dot + 1));
}

bool starts_with(std::string_view s, std::string_view p) {
  return s.substr(0, p.size()) == p;
}

// Guesses the format from the first bytes; automatic if unknown.
MeshFormat sniff(std::string_view b) {
  if (starts_with(b, "ply\n") || starts_with(b, "ply\r\n")) return MeshFormat::ply;
  // Binary STL: 80-byte header, facet count, 50 bytes per facet (may start with "solid" too).
  if (b.size() >= 84) {
    const std::uint32_t n = intake::load<std::uint32_t>(b.data() + 80, true);
    if (b.size() == 84 + 50ull * n) return MeshFormat::stl;
  }
  // Skip white space and '#' comments, then look at the first word.
  std::size_t i = 0;
  for (;;) {
    while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
    if (i < b.size() && b[i] == '#') {
      while (i < b.size() && b[i] != '\n') ++i;
      continue;
    }
    break;
  }
  std::size_t j = i;
  while (j < b.size() && !std::isspace(static_cast<unsigned char>(b[j])) && j - i < 16) ++j;
  std::string_view w = b.substr(i, j - i);
  if (w.size() >= 3 && w.substr(w.size() - 3) == "OFF") return MeshFormat::off;
  if (w == "solid") return MeshFormat::stl;
  if (w == "v" || w == "vn" || w == "vt" || w == "f" || w == "o" || w == "g" || w == "mtllib" ||
      w == "usemtl" || w == "s")
    return MeshFormat::obj;
  return MeshFormat::automatic;
}

}  // namespace

MeshFormat parse_format(std::string_view name) {
  std::string n = lower(name);
  if (!n.empty() && n[0] == '.') n.erase(0, 1);
  if (n == "obj") return MeshFormat::obj;
  if (n == "off") return MeshFormat::off;
  if (n == "ply") return MeshFormat::ply;
  if (n == "stl") return MeshFormat::stl;
  throw Error(ErrorCode::unsupported_format,
              "unsupported mesh format '" + std::string(name) + "' (use obj, off, ply or stl)");
}

const char* to_string(MeshFormat f) {
  switch (f) {
    case MeshFormat::automatic:
      return "auto";
    case MeshFormat::obj:
      return "obj";
    case MeshFormat::off:
      return "off";
    case MeshFormat::ply:
      return "ply";
    case MeshFormat::stl:
      return "stl";
  }
  return "auto";
}

Mesh read_mesh_buffer(std::string_view bytes, const std::string& name, const ReadOptions& options,
                      IntakeReport* report) {
  if (options.fill_holes != 0) {
    FillHolesOptions fo;
    fo.max_hole_edges = options.fill_holes;
    validate(fo);
  }
  if (bytes.size() > options.max_bytes)
    throw Error(ErrorCode::too_large, "the mesh is " + std::to_string(bytes.size()) +
                                          " bytes, over the limit of " +
                                          std::to_string(options.max_bytes));
  bool blank = true;
  for (char c : bytes)
    if (!std::isspace(static_cast<unsigned char>(c))) {
      blank = false;
      break;
    }
  if (blank) throw Error(ErrorCode::empty_mesh, "the mesh file '" + name + "' is empty");
  MeshFormat f = options.format;
  if (f == MeshFormat::automatic) {
    std::string ext = extension(name);
    if (ext == "obj" || ext == "off" || ext == "ply" || ext == "stl") f = parse_format(ext);
  }
  // A UTF-8 byte order mark before a text format is skipped (binary STL keeps its header).
  std::string_view text = bytes;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  if (f == MeshFormat::automatic) f = sniff(text);
  if (f == MeshFormat::automatic)
    throw Error(ErrorCode::unsupported_format,
                "cannot tell the format of '" + name +
                    "' from its name or content (expected OBJ, OFF, PLY or STL)");
  // Indices are 32-bit: no limit may exceed what they address (STL: 3 corners per facet).
  ReadOptions o = options;
  o.max_vertices = std::min<std::size_t>(o.max_vertices, INT32_MAX - 1);
  o.max_faces = std::min<std::size_t>(o.max_faces, INT32_MAX / 3 - 1);
  IntakeReport local;
  IntakeReport& r = report ? *report : local;
  r = IntakeReport{};
  r.format = f;
  intake::RawMesh raw;
  switch (f) {
    case MeshFormat::off:
      raw = intake::read_off(text, o);
      break;
    case MeshFormat::obj:
      raw = intake::read_obj(text, o);
      break;
    case MeshFormat::ply:
      raw = intake::read_ply(text, o);
      break;
    case MeshFormat::stl:
      raw = intake::read_stl(bytes, o);
      break;
    case MeshFormat::automatic:
      break;
  }
  Mesh mesh = intake::build_mesh(raw, o, r);
  if (options.fill_holes != 0) fill_mesh_holes(mesh, options.fill_holes, r);
  return mesh;
}

void fill_mesh_holes(Mesh& mesh, int max_edges, IntakeReport& r, const Progress& progress) {
  FillHolesOptions fo;
  fo.max_hole_edges = max_edges;
  const FillHolesReport fr = fill_holes(mesh, fo, progress);
  r.fill_max_edges = max_edges;
  r.holes_filled = fr.holes_filled;
  r.hole_edges_filled = fr.edges_filled;
  r.holes_left = fr.holes_left;
  r.hole_edges_left = fr.edges_left;
  r.fill_vertices_added = fr.vertices_added;
  r.fill_faces_added = fr.faces_added;
}

Mesh read_mesh_file(const std::string& path, const ReadOptions& options, IntakeReport* report) {
  std::error_code ec;
  auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st))
    throw Error(ErrorCode::io_error, "cannot read '" + path + "': no such file");
  if (!std::filesystem::is_regular_file(st))
    throw Error(ErrorCode::io_error, "cannot read '" + path + "': not a regular file");
  std::unique_ptr<FILE, int (*)(FILE*)> in(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!in) throw Error(ErrorCode::io_error, "cannot read '" + path + "': " + std::strerror(errno));
  auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(ErrorCode::io_error, "cannot read '" + path + "': " + ec.message());
  if (size > options.max_bytes)
    throw Error(ErrorCode::too_large, "'" + path + "' is " + std::to_string(size) +
                                          " bytes, over the limit of " +
                                          std::to_string(options.max_bytes));
  std::string bytes(static_cast<std::size_t>(size), '\0');
  std::size_t got = size ? std::fread(bytes.data(), 1, bytes.size(), in.get()) : 0;
  if (got != bytes.size())
    throw Error(ErrorCode::io_error, "cannot read '" + path + "': short read");
  return read_mesh_buffer(bytes, path, options, report);
}

}  // namespace meshrig
