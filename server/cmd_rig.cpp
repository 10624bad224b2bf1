// meshrig rig MESH -o OUTDIR: extract the skeleton (or read one: --skeleton), compute the
// skinning weights and write OUTDIR/<name>.dae, <name>.glb and <name>.skeleton.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <tuple>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/exports.h"
#include "core/fill_holes.h"
#include "core/intake.h"
#include "core/pipeline.h"
#include "server/args.h"
#include "server/commands.h"

namespace meshrig::cli {

namespace {

// One line on stderr, redrawn in place: "[#####.....]  42% contraction".
class ProgressBar {
 public:
  void operator()(std::string_view stage, double fraction) {
    int pct = int(fraction * 100.0 + 0.5);
    if (stage == stage_ && pct == pct_) return;
    stage_ = std::string(stage);
    pct_ = pct;
    const int width = 30;
    int filled = pct * width / 100;
    std::fprintf(stderr, "\r[%.*s%.*s] %3d%% %-14s", filled, "##############################",
                 width - filled, "..............................", pct, stage_.c_str());
    std::fflush(stderr);
  }
  void finish() { if (!stage_.empty()) std::fputs("\n", stderr); }

 private:
  std::string stage_;
  int pct_ = -1;
};

void write_bytes(const std::filesystem::path& p, const std::string& data) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << data;
  out.close();
  if (!out) throw Error(ErrorCode::io_error, "cannot write " + p.string());
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error(ErrorCode::io_error, "cannot read " + p.string());
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw Error(ErrorCode::io_error, "cannot read " + p.string());
  return os.str();
}

// "dae,glb,json" -> the set of outputs; unknown or empty -> invalid_options.
struct Outputs {
  bool dae = false, glb = false, json = false;
};
Outputs parse_outputs(const std::string& list) {
  Outputs o;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "dae") o.dae = true;
    else if (item == "glb") o.glb = true;
    else if (item == "json") o.json = true;
    else
      throw Error(ErrorCode::invalid_options,
                  "--outputs: unknown output '" + item + "' (choose from dae, glb, json)");
  }
  if (!o.dae && !o.glb && !o.json) throw Error(ErrorCode::invalid_options, "--outputs: name at least one of dae, glb, json");
  return o;
}

UpAxis parse_up_axis(const std::string& s) {
  if (s == "y" || s == "Y") return UpAxis::y;
  if (s == "z" || s == "Z") return UpAxis::z;
  throw Error(ErrorCode::invalid_options, "--up-axis must be Y or Z, got '" + s + "'");
}

}  // namespace

int cmd_rig(int argc, char** argv) {
  CommandSpec spec{
      "rig",
      "meshrig rig MESH -o OUTDIR [options]",
      "Extract the skeleton of a closed mesh (or take --skeleton), compute the skinning "
      "weights; write OUTDIR/<name>.dae, <name>.glb, <name>.skeleton.json.",
      {{"output", "DIR", "output directory (created if missing)", "", 'o'},
       {"detail", "X", "0..1: fewer (0) to more (1) joints", "0.5"},
       {"max-joints", "N", "at most N joints (0: no cap)", "0"},
       {"extraction", "MODE",
        "stable (a remeshed proxy: leaves and joints move little under subdivision and "
        "scaling) or qem (the QEM proxy)",
        "stable"},
       {"skeleton", "FILE", "skeleton JSON to skin with: skips the extraction", ""},
       {"outputs", "LIST", "files to write, a subset of dae,glb,json", "dae,glb,json"},
       {"max-influences", "N", "joints per vertex in the weights, 1..8", "4"},
       {"up-axis", "Y|Z", "the mesh's up axis (COLLADA up_axis; glTF gets Y up)", "Y"},
       {"fill-holes", "N",
        "close holes of at most N boundary edges before the extraction (3..1000); "
        "the files keep the mesh as read",
        std::to_string(FillHolesOptions{}.max_hole_edges) + " when given", 0, "", true},
       {"quiet", "", "no progress bar on stderr"},
       {"json", "", "print a JSON summary on stdout"}},
      1,
      1};
  const std::optional<Args> parsed = parse_or_help(spec, argc, argv);
  if (!parsed) return 0;
  const Args& a = *parsed;
  auto out_dir = a.get("output");
  if (!out_dir || out_dir->empty()) throw Error(ErrorCode::invalid_options, "-o/--output DIR is required");
  RigOptions options;
  options.detail = a.get_double("detail", 0.5, 0.0, 1.0);
  options.max_joints = int(a.get_int("max-joints", 0, 0, 10000));
  options.max_influences = int(a.get_int("max-influences", 4, 1, 8));
  set_extraction(options, a.get_or("extraction", "stable"));
  validate(options);
  const Outputs outputs = parse_outputs(a.get_or("outputs", "dae,glb,json"));
  ExportOptions export_options;
  export_options.up_axis = parse_up_axis(a.get_or("up-axis", "Y"));
  const std::optional<std::string> skeleton_path = a.get("skeleton");
  if (skeleton_path && skeleton_path->empty()) throw Error(ErrorCode::invalid_options, "--skeleton needs a file");
  // A given skeleton is read (and validated) before the mesh: errors come first.
  Skeleton given;
  if (skeleton_path) given = read_skeleton_json(read_text(*skeleton_path));

  ReadOptions read_options;
  if (a.flag("fill-holes"))
    read_options.fill_holes = static_cast<int>(
        a.get_or("fill-holes", "").empty() ? FillHolesOptions{}.max_hole_edges
                                           : a.get_int("fill-holes", 0, 3, kMaxHoleEdges));

  const std::filesystem::path mesh_path = a.positionals[0];
  IntakeReport report;
  Mesh mesh = read_mesh_file(mesh_path.string(), read_options, &report);
  // Extraction needs a closed manifold; skinning with a given skeleton does not.
  if (!skeleton_path) require_riggable(diagnose(mesh, report));

  ProgressBar bar;
  Progress progress;
  if (!a.flag("quiet")) progress.fn = [&bar](std::string_view s, double f) { bar(s, f); };
  RigResult result = skeleton_path ? skin_mesh(mesh, given, options, progress)
                                   : rig_mesh(mesh, options, progress);
  bar.finish();

  std::error_code ec;
  std::filesystem::create_directories(*out_dir, ec);
  if (ec) throw Error(ErrorCode::io_error, "cannot create " + *out_dir + ": " + ec.message());
  const std::string name = mesh_path.stem().string();
  export_options.name = name;
  const std::filesystem::path dir(*out_dir);
  nlohmann::ordered_json written = nlohmann::ordered_json::object();
  const auto t0 = std::chrono::steady_clock::now();
  const RigFiles files = write_rig_files(mesh, result.skeleton, result.weights, export_options,
                                         RigOutputs{outputs.json, outputs.dae, outputs.glb});
  for (const auto& [want, key, ext, bytes] :
       {std::tuple{outputs.dae, "dae", ".dae", &files.dae}, std::tuple{outputs.glb, "glb", ".glb", &files.glb},
        std::tuple{outputs.json, "skeleton", ".skeleton.json", &files.json}}) {
    if (!want) continue;
    const auto f = dir / (name + ext);
    write_bytes(f, *bytes);
    written[key] = f.string();
  }
  result.stage_seconds.emplace_back(
      "export", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  if (a.flag("json")) {
    nlohmann::ordered_json j;
    j["mesh"] = mesh_path.string();
    j["vertices"] = mesh.input_V.rows();
    j["faces"] = mesh.input_F.rows();
    j["joints"] = result.skeleton.joints.size();
    if (report.fill_max_edges > 0)
      j["fill_holes"] = {{"holes_filled", report.holes_filled},
                         {"edges_filled", report.hole_edges_filled},
                         {"holes_left", report.holes_left},
                         {"edges_left", report.hole_edges_left},
                         {"vertices_added", report.fill_vertices_added},
                         {"faces_added", report.fill_faces_added}};
    nlohmann::ordered_json st = nlohmann::ordered_json::object();
    double total = 0;
    for (const auto& [stage, s] : result.stage_seconds) { st[stage] = s; total += s; }
    j["stage_seconds"] = st;
    j["total_seconds"] = total;
    j["outputs"] = written;
    std::printf("%s\n", j.dump().c_str());
  }
  return 0;
}

}  // namespace meshrig::cli
