// meshrig_bench: the benchmark suite, side by side with CGAL's mean-curvature-flow skeleton.
//
//   meshrig_bench suite [--meshes man:0,1,2,3;elephant:0] [--format ply|off] [--out DIR]
//                       [--data DIR] [--repeat N] [--cgal-cap SECONDS] [--no-cgal]
//                       [--reuse-cgal all|LABEL,...]
//       for every mesh and Loop level: make the mesh file, run the CGAL peer and our full
//       pipeline each in its own process (so peak memory is per size), then write
//       DIR/latest.md, DIR/latest.json and DIR/latest.svg. --reuse-cgal takes CGAL's numbers
//       (e.g. for man-3) from an earlier suite run on the same mesh files (CGAL does not change; saves minutes).
//   meshrig_bench make BASE.off LEVELS OUT.(ply|off)   Loop-subdivide and write a mesh
//   meshrig_bench run MESH [--out DIR] [--repeat N] [--cgal-json F --cgal-skeleton F] [--named BASE.off]
//       read, diagnose, rig (skeleton + weights), write .skeleton.json/.dae/.glb; prints JSON.
//       --named: the named-extremity check of the tests against BASE.off (the mesh MESH was
//       subdivided from; its file name picks the rules of tests/skeleton_quality.h)
//   meshrig_bench report RUN.json... | latest.json --out DIR   tables, JSON and plot again
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/exports.h"
#include "core/intake.h"
#include "core/pipeline.h"
#include "core/subdivide.h"
#include "core/winding_number.h"
#include "tests/skeleton_quality.h"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using namespace meshrig;

namespace {

// ---------------------------------------------------------------- measuring

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU seconds of this process (all threads) so far. On a shared machine wall time grows with
// the load; CPU time barely does.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double load_average() {
  std::ifstream la("/proc/loadavg");
  double l = 0;
  la >> l;
  return l;
}

// Peak resident set size of this process so far, MiB.
double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Rounds to a multiple of step (a power of ten), printing short: round(x * 1e4) / 1e4.
double round_to(double x, double step) {
  const double inv = std::round(1.0 / step);
  return std::round(x * inv) / inv;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error(ErrorCode::io_error, "cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& data) {
  std::ofstream out(p, std::ios::binary);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  if (!out) throw Error(ErrorCode::io_error, "cannot write " + p.string());
}

// ---------------------------------------------------------------- mesh files for the suite

// The suite's own reader for the shared base meshes (triangle OFF); the pipeline under test
// reads with intake.
void read_base_off(const fs::path& path, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  const std::string text = read_text(path);
  const char* p = text.c_str();
  char* end = nullptr;
  auto skip = [&] {
    for (;;) {
      while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') ++p;
      if (*p != '#') return;
      while (*p && *p != '\n') ++p;
    }
  };
  skip();
  if (std::strncmp(p, "OFF", 3) != 0) throw Error(ErrorCode::malformed_file, path.string() + ": not OFF");
  p += 3;
  long n[3];
  for (long& x : n) {
    skip();
    x = std::strtol(p, &end, 10);
    if (end == p) throw Error(ErrorCode::malformed_file, path.string() + ": bad header");
    p = end;
  }
  V.resize(n[0], 3);
  F.resize(n[1], 3);
  for (long i = 0; i < n[0]; ++i)
    for (int k = 0; k < 3; ++k) {
      skip();
      V(i, k) = std::strtod(p, &end);
      if (end == p) throw Error(ErrorCode::malformed_file, path.string() + ": bad vertex");
      p = end;
    }
  for (long i = 0; i < n[1]; ++i) {
    skip();
    const long k = std::strtol(p, &end, 10);
    if (k != 3) throw Error(ErrorCode::malformed_file, path.string() + ": only triangles");
    p = end;
    for (int c = 0; c < 3; ++c) {
      F(i, c) = static_cast<int>(std::strtol(p, &end, 10));
      if (end == p) throw Error(ErrorCode::malformed_file, path.string() + ": bad face");
      p = end;
    }
  }
}

void write_off(const fs::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::string s = "OFF\n" + std::to_string(V.rows()) + " " + std::to_string(F.rows()) + " 0\n";
  s.reserve(s.size() + V.rows() * 40 + F.rows() * 28);
  char buf[128];
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const int n = std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g\n", V(i, 0), V(i, 1), V(i, 2));
    s.append(buf, n);
  }
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    const int n = std::snprintf(buf, sizeof buf, "3 %d %d %d\n", F(i, 0), F(i, 1), F(i, 2));
    s.append(buf, n);
  }
  write_text(path, s);
}

// Binary little-endian PLY, float32 positions, uchar/int32 face lists (what scanners write).
void write_ply(const fs::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(V.rows()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t head = s.size();
  s.resize(head + V.rows() * 12 + F.rows() * 13);
  char* out = s.data() + head;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      const float x = static_cast<float>(V(i, k));
      std::memcpy(out, &x, 4);
      out += 4;
    }
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    *out++ = 3;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t x = F(i, k);
      std::memcpy(out, &x, 4);
      out += 4;
    }
  }
  write_text(path, s);
}

// ---------------------------------------------------------------- skeleton quality

// The skeleton issue's figures for any skeleton given as nodes and edges: node count, leaves
// (degree-1 nodes), and the fraction of points sampled along the edges (every diag/500, at
// least two per edge) and of nodes that lie inside the mesh (winding number > 0.5).
json skeleton_quality(const WindingNumber& wn, double diagonal, const Eigen::MatrixXd& nodes,
                      const std::vector<std::pair<int, int>>& edges) {
  std::vector<int> degree(nodes.rows(), 0);
  for (auto [a, b] : edges) {
    ++degree[a];
    ++degree[b];
  }
  const double spacing = diagonal / 500.0;
  std::vector<Eigen::Vector3d> samples;
  double length = 0;
  for (auto [a, b] : edges) {
    const Eigen::Vector3d p = nodes.row(a).transpose(), q = nodes.row(b).transpose();
    const double len = (q - p).norm();
    length += len;
    const int n = std::max(2, static_cast<int>(std::ceil(len / spacing)));
    for (int k = 0; k < n; ++k) samples.push_back(p + (k + 0.5) / n * (q - p));
  }
  Eigen::MatrixXd Q(samples.size(), 3);
  for (std::size_t i = 0; i < samples.size(); ++i) Q.row(i) = samples[i].transpose();
  const Eigen::VectorXd w = wn(Q);
  const Eigen::VectorXd wj = wn(nodes);
  const long inside = (w.array() > 0.5).count();
  const long nodes_inside = (wj.array() > 0.5).count();
  long leaves = 0, branches = 0;
  for (int d : degree) {
    leaves += d == 1;
    branches += d >= 3;
  }
  json q;
  q["joints"] = nodes.rows();
  q["bones"] = edges.size();
  q["leaves"] = leaves;
  q["branch_points"] = branches;
  q["bone_samples"] = samples.size();
  q["inside_fraction"] = samples.empty() ? 0.0 : round_to(double(inside) / samples.size(), 1e-4);
  q["joints_inside_fraction"] = nodes.rows() ? round_to(double(nodes_inside) / nodes.rows(), 1e-4) : 0.0;
  q["bone_length_over_diagonal"] = round_to(length / diagonal, 1e-3);
  return q;
}

// CGAL's skeleton as written by cgal_skeleton --skeleton-out ("v x y z" / "e i j" lines).
void read_node_edge_file(const fs::path& path, Eigen::MatrixXd& nodes,
                         std::vector<std::pair<int, int>>& edges) {
  std::istringstream in(read_text(path));
  std::vector<Eigen::Vector3d> pts;
  std::string tag;
  while (in >> tag) {
    if (tag == "v") {
      Eigen::Vector3d p;
      in >> p[0] >> p[1] >> p[2];
      pts.push_back(p);
    } else if (tag == "e") {
      int a, b;
      in >> a >> b;
      edges.emplace_back(a, b);
    } else {
      throw Error(ErrorCode::malformed_file, path.string() + ": bad line tag " + tag);
    }
  }
  nodes.resize(pts.size(), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) nodes.row(i) = pts[i].transpose();
  for (auto [a, b] : edges)
    if (a < 0 || b < 0 || a >= nodes.rows() || b >= nodes.rows())
      throw Error(ErrorCode::malformed_file, path.string() + ": edge index out of range");
}

// ---------------------------------------------------------------- argument helpers

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  bool has(const std::string& k) const { return options.count(k) > 0; }
  std::string get(const std::string& k, const std::string& dflt) const {
    auto it = options.find(k);
    return it == options.end() ? dflt : it->second;
  }
};

Args parse_args(int argc, char** argv, int first, const std::vector<std::string>& flags) {
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) == 0) {
      const std::string k = s.substr(2);
      if (std::find(flags.begin(), flags.end(), k) != flags.end()) {
        a.options[k] = "1";
      } else if (i + 1 < argc) {
        a.options[k] = argv[++i];
      } else {
        throw Error(ErrorCode::invalid_options, "option --" + k + " needs a value");
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

// ---------------------------------------------------------------- make

int cmd_make(const Args& a) {
  if (a.positional.size() != 3) {
    std::cerr << "usage: meshrig_bench make BASE.off LEVELS OUT.(ply|off)\n";
    return 2;
  }
  Eigen::MatrixXd V, Vs;
  Eigen::MatrixXi F, Fs;
  read_base_off(a.positional[0], V, F);
  const double t0 = now();
  loop_subdivide(V, F, {std::stoi(a.positional[1])}, Vs, Fs);
  const double t1 = now();
  const fs::path out = a.positional[2];
  if (out.extension() == ".ply") {
    write_ply(out, Vs, Fs);
  } else {
    write_off(out, Vs, Fs);
  }
  json j;
  j["file"] = out.string();
  j["vertices"] = Vs.rows();
  j["faces"] = Fs.rows();
  j["subdivide_seconds"] = round_to(t1 - t0, 1e-4);
  j["write_seconds"] = round_to(now() - t1, 1e-4);
  j["bytes"] = fs::file_size(out);
  std::cout << j.dump() << "\n";
  return 0;
}

// ---------------------------------------------------------------- run (our pipeline)

struct Stage {
  std::string name;
  double seconds;
  double hwm_mb;       // peak RSS when the stage ended
  double cpu_seconds;  // CPU time of all threads during the stage
};

int cmd_run(const Args& a) {
  if (a.positional.size() != 1) {
    std::cerr << "usage: meshrig_bench run MESH [--out DIR] [--repeat N] [--cgal-json F --cgal-skeleton F] "
                 "[--named BASE.off]\n";
    return 2;
  }
  const std::string mesh_path = a.positional[0];
  const fs::path out_dir = a.get("out", fs::temp_directory_path().string());
  const int repeat = std::max(1, std::stoi(a.get("repeat", "1")));
  fs::create_directories(out_dir);
  const std::string stem = fs::path(mesh_path).stem().string();

  json j;
  j["mesh_file"] = mesh_path;
  j["file_bytes"] = fs::file_size(mesh_path);
  j["repeat"] = repeat;
  std::vector<Stage> best;
  double best_total = 1e300;
  Mesh mesh;
  RigResult rig;
  std::vector<Stage> stages;  // of the current repeat
  try {
    for (int r = 0; r < repeat; ++r) {
      stages.clear();
      auto stage = [&](const std::string& name, double t0, double c0) {
        stages.push_back({name, now() - t0, peak_rss_mb(), cpu_now() - c0});
      };
      mesh = Mesh();
      rig = RigResult();
      double t = now(), c = cpu_now();
      IntakeReport report;
      ReadOptions ro;
      ro.max_bytes = std::size_t(1) << 30;  // the 1.1M OFF is ~100 MB; don't let the cap decide
      mesh = read_mesh_file(mesh_path, ro, &report);
      stage("read", t, c);
      t = now(), c = cpu_now();
      require_riggable(diagnose(mesh, report));
      stage("diagnose", t, c);
      t = now(), c = cpu_now();
      // rig_mesh times its stages (wall); CPU per stage from the progress reports: every
      // stage's last report (fraction 1) marks its end.
      std::vector<std::pair<std::string, double>> cpu_marks;
      Progress progress;
      progress.fn = [&](std::string_view name, double) {
        if (cpu_marks.empty() || cpu_marks.back().first != name) cpu_marks.emplace_back(std::string(name), 0.0);
        cpu_marks.back().second = cpu_now();
      };
      RigOptions options;
      rig = rig_mesh(mesh, options, progress);
      const double rig_seconds = now() - t, rig_cpu = cpu_now() - c;
      std::map<std::string, double> stage_cpu;
      double prev = c;
      for (const auto& [name, at] : cpu_marks) {
        stage_cpu[name] += at - prev;
        prev = at;
      }
      double accounted = 0, accounted_cpu = 0;
      for (const auto& [name, s] : rig.stage_seconds) {
        const double sc = stage_cpu.count(name) ? stage_cpu[name] : 0.0;
        stages.push_back({name, s, peak_rss_mb(), sc});
        accounted += s;
        accounted_cpu += sc;
      }
      if (rig_seconds - accounted > 1e-3)
        stages.push_back({"rig_other", rig_seconds - accounted, peak_rss_mb(), std::max(0.0, rig_cpu - accounted_cpu)});
      // As `meshrig rig` does (write_rig_files: COLLADA on its own thread).
      t = now(), c = cpu_now();
      {
        const RigFiles files = write_rig_files(mesh, rig.skeleton, rig.weights);
        write_text(out_dir / (stem + ".dae"), files.dae);
        write_text(out_dir / (stem + ".skeleton.json"), files.json);
        write_text(out_dir / (stem + ".glb"), files.glb);
      }
      stage("write_exports", t, c);
      double total = 0;
      for (const Stage& s : stages) total += s.seconds;
      if (total < best_total) {
        best_total = total;
        best = stages;
      }
      j["load_average"].push_back(load_average());
    }
  } catch (const Error& e) {
    j["error"] = std::string(to_string(e.code())) + ": " + e.what();
    json done = json::array();  // what finished before the error
    for (const Stage& s : stages) done.push_back({{"name", s.name}, {"seconds", round_to(s.seconds, 1e-4)}});
    j["stages_before_error"] = done;
  }
  j["peak_rss_mb"] = round_to(peak_rss_mb(), 0.1);  // before scoring: the pipeline's own peak
  j["vertices"] = mesh.V.rows();
  j["faces"] = mesh.F.rows();
  if (!j.contains("error")) {
    json st = json::array();
    for (const Stage& s : best)
      st.push_back({{"name", s.name},
                    {"seconds", round_to(s.seconds, 1e-4)},
                    {"cpu_seconds", round_to(s.cpu_seconds, 1e-4)},
                    {"hwm_mb", round_to(s.hwm_mb, 0.1)}});
    j["stages"] = st;
    j["total_seconds"] = round_to(best_total, 1e-4);
    double cpu = 0;
    for (const Stage& s : best) cpu += s.cpu_seconds;
    j["total_cpu_seconds"] = round_to(cpu, 1e-4);
    for (const char* ext : {".skeleton.json", ".dae", ".glb"})
      j["output_bytes"][std::string(ext).substr(1)] = fs::file_size(out_dir / (stem + ext));
  }

  // Quality figures, after the peak was taken.
  const bool have_cgal_skeleton = a.has("cgal-skeleton") && fs::exists(a.get("cgal-skeleton", ""));
  if (mesh.V.rows() > 0 && (!j.contains("error") || have_cgal_skeleton)) {
    const WindingNumber wn(mesh.V, mesh.F);
    const double diagonal = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
    if (!j.contains("error")) {
      const auto& joints = rig.skeleton.joints;
      Eigen::MatrixXd nodes(joints.size(), 3);
      std::vector<std::pair<int, int>> edges;
      for (std::size_t i = 0; i < joints.size(); ++i) {
        nodes.row(i) = joints[i].position.transpose();
        if (joints[i].parent >= 0) edges.emplace_back(joints[i].parent, static_cast<int>(i));
      }
      j["quality"] = skeleton_quality(wn, diagonal, nodes, edges);
      if (a.has("named")) {
        // The tests' rule (tests/resolution_test.cpp): points from the base mesh, a leaf
        // within 0.05 of its diagonal at each, at most 3 leaves beyond them.
        const fs::path base = a.get("named", "");
        const Mesh bm = read_mesh_file(base.string());
        const auto named = quality::named_extremities(base.filename().string(), bm);
        if (!named.empty()) {
          const auto c = quality::check_extremities(named, rig.skeleton, quality::diagonal(bm.V));
          j["quality"]["extremities_named"] = named.size();
          j["quality"]["extremities_found"] = c.found();
          j["quality"]["extremities_pass"] = c.passes();
          json miss = json::array();
          for (std::size_t i = 0; i < named.size(); ++i)
            if (!(c.nearest_leaf[i] < 0.05 * c.diagonal))
              miss.push_back({{"name", named[i].name}, {"nearest_leaf_diagonals", round_to(c.nearest_leaf[i] / c.diagonal, 1e-3)}});
          j["quality"]["extremities_missed"] = miss;
        }
      }
    }
    if (have_cgal_skeleton) {
      Eigen::MatrixXd nodes;
      std::vector<std::pair<int, int>> edges;
      read_node_edge_file(a.get("cgal-skeleton", ""), nodes, edges);
      j["cgal_quality"] = skeleton_quality(wn, diagonal, nodes, edges);
    }
  }
  std::cout << j.dump() << "\n";
  return j.contains("error") ? 3 : 0;
}

// ---------------------------------------------------------------- report

std::string fmt(double x, int digits = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}

std::string fmt_seconds(double s) { return s < 0.1 ? fmt(s, 3) : s < 10 ? fmt(s, 2) : fmt(s, 1); }

std::string human_count(double n) {
  auto trim = [](std::string s) {
    if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
    return s;
  };
  if (n >= 1e6) return trim(fmt(n / 1e6, n >= 1e7 ? 0 : 1)) + "M";
  if (n >= 1e3) return trim(fmt(n / 1e3, n >= 1e4 ? 0 : 1)) + "k";
  return fmt(n, 0);
}

// Time against vertex count, log-log, both systems; one line per mesh family.
std::string svg_plot(const json& results) {
  struct Pt {
    double n, t;
  };
  std::map<std::string, std::vector<Pt>> ours, cgal, ours_cpu, cgal_cpu;
  std::vector<std::pair<double, double>> cgal_skipped;  // (n, the cap)
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const auto& r : results) {
    const std::string family = r.value("family", "mesh");
    const double n = r.value("vertices", 0.0);
    if (n <= 0) continue;
    xmin = std::min(xmin, n);
    xmax = std::max(xmax, n);
    if (r.contains("total_seconds")) {
      const double t = r["total_seconds"];
      ours[family].push_back({n, t});
      ymin = std::min(ymin, t);
      ymax = std::max(ymax, t);
      const double c = r.value("total_cpu_seconds", 0.0);
      if (c > 0) ours_cpu[family].push_back({n, c}), ymin = std::min(ymin, c);
    }
    if (r.contains("cgal") && r["cgal"].contains("skeleton_seconds")) {
      const double t = r["cgal"]["skeleton_seconds"];
      cgal[family].push_back({n, t});
      ymin = std::min(ymin, t);
      ymax = std::max(ymax, t);
      const double c = r["cgal"].value("skeleton_cpu_seconds", 0.0);
      if (c > 0) cgal_cpu[family].push_back({n, c}), ymin = std::min(ymin, c);
    } else if (r.contains("cgal") && r["cgal"].contains("cap_seconds")) {
      cgal_skipped.push_back({n, r["cgal"]["cap_seconds"].get<double>()});
    }
  }
  for (auto [n, cap] : cgal_skipped) ymax = std::max(ymax, cap);
  // Targets of the issue: 280k in 4 s, 1.1M in 20 s.
  const std::vector<Pt> targets = {{279890, 4}, {1119554, 20}};
  for (const Pt& p : targets)
    if (xmax >= p.n * 0.9) ymax = std::max(ymax, p.t), xmax = std::max(xmax, p.n);
  if (xmax <= 0) return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"/>\n";
  if (ymax <= 0) ymin = 0.01, ymax = 1;
  const double lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax));
  const double ly0 = std::floor(std::log10(std::max(ymin, 1e-3))), ly1 = std::ceil(std::log10(ymax));
  const double W = 720, H = 480, L = 80, R = 220, T = 40, B = 60;
  auto X = [&](double n) { return L + (std::log10(n) - lx0) / std::max(1.0, lx1 - lx0) * (W - L - R); };
  auto Y = [&](double t) {
    return H - B - (std::log10(std::max(t, 1e-3)) - ly0) / std::max(1.0, ly1 - ly0) * (H - T - B);
  };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << " " << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << L << "\" y=\"24\" font-size=\"15\">Time against vertex count (log-log): wall, and CPU</text>\n";
  for (double e = lx0; e <= lx1; ++e) {
    const double x = X(std::pow(10, e));
    s << "<line x1=\"" << x << "\" y1=\"" << T << "\" x2=\"" << x << "\" y2=\"" << H - B
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << x << "\" y=\"" << H - B + 18
      << "\" text-anchor=\"middle\">" << human_count(std::pow(10, e)) << "</text>\n";
  }
  for (double e = ly0; e <= ly1; ++e) {
    const double v = std::pow(10, e), y = Y(v);
    s << "<line x1=\"" << L << "\" y1=\"" << y << "\" x2=\"" << W - R << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << L - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
      << (v < 1 ? fmt(v, static_cast<int>(-e)) : fmt(v, 0)) << " s</text>\n";
  }
  s << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\"" << H - T - B
    << "\" fill=\"none\" stroke=\"#444\"/>\n";
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 18 << "\" text-anchor=\"middle\">vertices</text>\n";
  const char* our_color = "#1f77b4";
  const char* cgal_color = "#d62728";
  auto series = [&](const std::map<std::string, std::vector<Pt>>& m, const char* color, bool dashed,
                    bool thin = false) {
    for (auto [family, pts] : m) {
      std::sort(pts.begin(), pts.end(), [](const Pt& a, const Pt& b) { return a.n < b.n; });
      if (pts.size() > 1) {
        s << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"" << (thin ? 1 : 2) << "\""
          << (dashed ? " stroke-dasharray=\"6,4\"" : "") << (thin ? " stroke-opacity=\"0.6\"" : "")
          << " points=\"";
        for (const Pt& p : pts) s << X(p.n) << "," << Y(p.t) << " ";
        s << "\"/>\n";
      }
      for (const Pt& p : pts) {
        if (thin) {
          s << "<circle cx=\"" << X(p.n) << "\" cy=\"" << Y(p.t) << "\" r=\"3\" fill=\"white\" stroke=\"" << color
            << "\"/>\n";
        } else if (family == "man") {
          s << "<circle cx=\"" << X(p.n) << "\" cy=\"" << Y(p.t) << "\" r=\"4\" fill=\"" << color << "\"/>\n";
        } else {
          s << "<rect x=\"" << X(p.n) - 4 << "\" y=\"" << Y(p.t) - 4 << "\" width=\"8\" height=\"8\" fill=\""
            << color << "\"/>\n<text x=\"" << X(p.n) + 6 << "\" y=\"" << Y(p.t) - 6 << "\" fill=\"" << color
            << "\" font-size=\"10\">" << family << "</text>\n";
        }
      }
    }
  };
  series(cgal_cpu, cgal_color, true, true);
  series(ours_cpu, our_color, false, true);
  series(cgal, cgal_color, true);
  series(ours, our_color, false);
  for (auto [n, cap] : cgal_skipped)
    s << "<text x=\"" << X(n) << "\" y=\"" << Y(cap) - 6 << "\" fill=\"" << cgal_color
      << "\" text-anchor=\"middle\" font-size=\"10\">CGAL skipped (&gt; " << fmt(cap, 0) << " s)</text>\n"
      << "<path d=\"M" << X(n) - 5 << "," << Y(cap) + 5 << " L" << X(n) << "," << Y(cap) - 3 << " L" << X(n) + 5
      << "," << Y(cap) + 5 << "\" fill=\"none\" stroke=\"" << cgal_color << "\" stroke-width=\"2\"/>\n";
  for (const Pt& p : targets)
    if (p.n <= std::pow(10, lx1) && p.n >= std::pow(10, lx0))
      s << "<path d=\"M" << X(p.n) - 5 << "," << Y(p.t) - 5 << " L" << X(p.n) + 5 << "," << Y(p.t) + 5 << " M"
        << X(p.n) - 5 << "," << Y(p.t) + 5 << " L" << X(p.n) + 5 << "," << Y(p.t) - 5
        << "\" stroke=\"#2ca02c\" stroke-width=\"2\"/>\n";
  const double lx = W - R + 14;
  s << "<line x1=\"" << lx << "\" y1=\"" << T + 10 << "\" x2=\"" << lx + 24 << "\" y2=\"" << T + 10
    << "\" stroke=\"" << our_color << "\" stroke-width=\"2\"/><text x=\"" << lx + 30 << "\" y=\"" << T + 14
    << "\">meshrig, full pipeline</text>\n";
  s << "<line x1=\"" << lx << "\" y1=\"" << T + 30 << "\" x2=\"" << lx + 24 << "\" y2=\"" << T + 30
    << "\" stroke=\"" << cgal_color << "\" stroke-width=\"2\" stroke-dasharray=\"6,4\"/><text x=\"" << lx + 30
    << "\" y=\"" << T + 34 << "\">CGAL 5.5 MCF skeleton only</text>\n";
  s << "<circle cx=\"" << lx + 12 << "\" cy=\"" << T + 50 << "\" r=\"4\" fill=\"#444\"/><text x=\"" << lx + 30
    << "\" y=\"" << T + 54 << "\">man.off, Loop levels 0-3</text>\n";
  s << "<rect x=\"" << lx + 8 << "\" y=\"" << T + 66 << "\" width=\"8\" height=\"8\" fill=\"#444\"/><text x=\""
    << lx + 30 << "\" y=\"" << T + 74 << "\">other meshes</text>\n";
  s << "<path d=\"M" << lx + 7 << "," << T + 85 << " L" << lx + 17 << "," << T + 95 << " M" << lx + 7 << ","
    << T + 95 << " L" << lx + 17 << "," << T + 85 << "\" stroke=\"#2ca02c\" stroke-width=\"2\"/><text x=\""
    << lx + 30 << "\" y=\"" << T + 94 << "\">target (280k: 4 s, 1.1M: 20 s)</text>\n";
  s << "<circle cx=\"" << lx + 12 << "\" cy=\"" << T + 110 << "\" r=\"3\" fill=\"white\" stroke=\"#444\"/><text x=\""
    << lx + 30 << "\" y=\"" << T + 114 << "\">thin, hollow: CPU time</text>\n";
  s << "<text x=\"" << lx + 30 << "\" y=\"" << T + 128 << "\" font-size=\"10\">(all threads; steadier than</text>\n";
  s << "<text x=\"" << lx + 30 << "\" y=\"" << T + 140 << "\" font-size=\"10\">wall on a loaded machine)</text>\n";
  s << "</svg>\n";
  return s.str();
}

std::string markdown_table(const json& results, const json& machine) {
  std::ostringstream md;
  md << "| mesh | vertices | read | skeleton | weights | exports | **meshrig wall** | meshrig CPU | peak MB "
        "| joints | leaves | inside | extremities | **CGAL wall** | CGAL CPU | CGAL peak MB | CGAL nodes | CGAL leaves "
        "| CGAL inside | **CGAL / ours** wall | CPU |\n";
  md << "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: "
        "| ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const auto& r : results) {
    md << "| " << r.value("label", "?") << " | " << r.value("vertices", 0) << " | ";
    if (r.contains("total_seconds")) {
      double read = 0, skel = 0, weights = 0, exports = 0;
      for (const auto& s : r["stages"]) {
        const std::string n = s["name"];
        const double t = s.value("cpu_seconds", 0.0);
        if (n == "read" || n == "diagnose") read += t;
        else if (n.rfind("write_", 0) == 0) exports += t;
        else if (n.find("weight") != std::string::npos || n.find("skin") != std::string::npos) weights += t;
        else skel += t;
      }
      md << fmt_seconds(read) << " | " << fmt_seconds(skel) << " | " << fmt_seconds(weights) << " | "
         << fmt_seconds(exports) << " | **" << fmt_seconds(r["total_seconds"]) << "** | "
         << fmt_seconds(r.value("total_cpu_seconds", 0.0)) << " | " << fmt(r["peak_rss_mb"], 0) << " | ";
      const auto& q = r["quality"];
      md << q.value("joints", 0) << " | " << q.value("leaves", 0) << " | "
         << fmt(100.0 * q.value("inside_fraction", 0.0), 1) << "% | ";
      if (q.contains("extremities_named"))
        md << q.value("extremities_found", 0) << "/" << q.value("extremities_named", 0)
           << (q.value("extremities_pass", false) ? " ✓" : " ✗") << " | ";
      else
        md << "— | ";
    } else {
      md << "— | — | — | — | " << (r.contains("error") ? "error" : "—") << " | — | "
         << fmt(r.value("peak_rss_mb", 0.0), 0) << " | — | — | — | — | ";
    }
    if (r.contains("cgal") && r["cgal"].contains("skeleton_seconds")) {
      const auto& c = r["cgal"];
      const double cw = c["skeleton_seconds"], cc = c.value("skeleton_cpu_seconds", 0.0);
      md << "**" << fmt_seconds(cw) << "**" << (c.value("reused", false) ? "†" : "") << " | "
         << (cc > 0 ? fmt_seconds(cc) : "—") << " | " << fmt(c["peak_rss_mb"], 0) << " | "
         << c.value("skeleton_vertices", 0) << " | " << c.value("leaves", 0) << " | ";
      if (r.contains("cgal_quality")) {
        md << fmt(100.0 * r["cgal_quality"].value("inside_fraction", 0.0), 1) << "% | ";
      } else {
        md << "— | ";
      }
      if (r.contains("total_seconds")) {
        md << "**" << fmt(cw / r["total_seconds"].get<double>(), 1) << "×** | ";
        const double oc = r.value("total_cpu_seconds", 0.0);
        md << (cc > 0 && oc > 0 ? fmt(cc / oc, 1) + "×" : "—") << " |";
      } else {
        md << "— | — |";
      }
    } else {
      const std::string why = r.contains("cgal") ? r["cgal"].value("skipped", "not run") : "not run";
      md << why << " | — | — | — | — | — | — | — |";
    }
    md << "\n";
  }
  md << "\nread/skeleton/weights/exports: CPU seconds of the stage (all threads). read = read + diagnose; "
        "skeleton = every rig stage except weights; exports = skeleton JSON + COLLADA + GLB (bytes built and "
        "written). meshrig wall = sum of the stages' wall times, the best of the run's repeats; peak MB = the "
        "process's peak RSS. inside = fraction of points sampled along the bones (every diagonal/500) with "
        "generalized winding number > 0.5; leaves = degree-1 joints; extremities = named extremities "
        "(tests/skeleton_quality.h, taken from the base mesh) with a leaf within 0.05 diagonals, ✓ when "
        "also at most 3 leaves are beyond them (the test's rule). CGAL: "
        "`extract_mean_curvature_flow_skeleton`, default parameters, skeleton only (its read excluded); "
        "† = CGAL's numbers reused from an earlier run on the same file (`--reuse-cgal`).\n";

  // Per-stage detail.
  md << "\n| mesh | per stage: wall s / CPU s (peak RSS MB after the stage) |\n| --- | --- |\n";
  for (const auto& r : results) {
    if (!r.contains("stages")) continue;
    md << "| " << r.value("label", "?") << " |";
    for (const auto& s : r["stages"])
      md << " " << s["name"].get<std::string>() << " " << fmt_seconds(s["seconds"]) << " / "
         << fmt_seconds(s.value("cpu_seconds", 0.0)) << " (" << fmt(s["hwm_mb"], 0) << ");";
    md << " |\n";
  }

  // Targets of the issue, for the man series; judged on wall time, and on CPU time (an
  // estimate of an idle machine's wall time from above: no stage runs slower than its CPU time
  // when it has a core to itself) when the machine was loaded.
  auto find = [&](const std::string& label) -> const json* {
    for (const auto& r : results)
      if (r.value("label", "") == label) return &r;
    return nullptr;
  };
  const json* m0 = find("man-0");
  const json* m2 = find("man-2");
  const json* m3 = find("man-3");
  auto wall = [](const json* r) { return r && r->contains("total_seconds") ? (*r)["total_seconds"].get<double>() : -1.0; };
  auto cpu = [](const json* r) { return r && r->contains("total_cpu_seconds") ? (*r)["total_cpu_seconds"].get<double>() : -1.0; };
  auto verdict = [](bool ok) { return ok ? "**met**" : "**missed**"; };
  auto both = [&](double w, double c, double limit, const char* unit) {
    std::string t = fmt_seconds(w) + unit + " wall " + verdict(w <= limit);
    if (c > 0) t += ", " + fmt_seconds(c) + unit + " CPU " + verdict(c <= limit);
    return t;
  };
  md << "\nTargets (issue 7, man.off series):\n\n";
  if (wall(m2) > 0) {
    md << "- 280k full pipeline ≤ 4 s: " << both(wall(m2), cpu(m2), 4, " s") << "\n";
    if (m2->contains("cgal") && (*m2)["cgal"].contains("skeleton_seconds")) {
      const auto& c = (*m2)["cgal"];
      const double rw = c["skeleton_seconds"].get<double>() / wall(m2);
      md << "- 280k ≥ 10× faster than CGAL: " << fmt(rw, 1) << "× on wall " << verdict(rw >= 10);
      if (c.value("skeleton_cpu_seconds", 0.0) > 0 && cpu(m2) > 0) {
        const double rc = c["skeleton_cpu_seconds"].get<double>() / cpu(m2);
        md << ", " << fmt(rc, 1) << "× on CPU " << verdict(rc >= 10);
      }
      md << "\n";
    }
  } else {
    md << "- 280k: no pipeline result\n";
  }
  if (wall(m3) > 0) {
    const double peak = (*m3)["peak_rss_mb"];
    md << "- 1.1M ≤ 20 s: " << both(wall(m3), cpu(m3), 20, " s") << "\n";
    md << "- 1.1M peak ≤ 4 GB: " << fmt(peak / 1024.0, 2) << " GB " << verdict(peak <= 4096) << "\n";
  } else {
    md << "- 1.1M: no pipeline result\n";
  }
  if (wall(m0) > 0 && wall(m3) > 0) {
    const double n0 = (*m0)["vertices"], n3 = (*m3)["vertices"];
    const double gw = (wall(m3) / n3) / (wall(m0) / n0);
    md << "- time per vertex growth 17.5k → 1.1M ≤ 1.5×: " << fmt(gw, 2) << "× on wall " << verdict(gw <= 1.5) << " ("
       << fmt(1e6 * wall(m0) / n0, 1) << " → " << fmt(1e6 * wall(m3) / n3, 1) << " µs/vertex)";
    if (cpu(m0) > 0 && cpu(m3) > 0) {
      const double gc = (cpu(m3) / n3) / (cpu(m0) / n0);
      md << ", " << fmt(gc, 2) << "× on CPU " << verdict(gc <= 1.5) << " (" << fmt(1e6 * cpu(m0) / n0, 1) << " → "
         << fmt(1e6 * cpu(m3) / n3, 1) << " µs/vertex)";
    }
    md << "\n";
  }
  double lmin = 1e9, lmax = 0;
  for (const auto& r : results)
    if (r.contains("load_average"))
      for (const auto& l : r["load_average"]) lmin = std::min(lmin, l.get<double>()), lmax = std::max(lmax, l.get<double>());
  md << "\nMachine: " << machine.value("cpu", "?") << ", " << machine.value("cores", 0) << " cores, "
     << fmt(machine.value("memory_gb", 0.0), 0) << " GB RAM; load average " << machine.value("load", "?")
     << " at the start";
  if (lmax > 0) md << ", " << fmt(lmin, 1) << "–" << fmt(lmax, 1) << " during our runs";
  md << " (a shared machine: with a load above the 2 cores, wall times grow and CPU times are the steadier "
        "figure). Date: " << machine.value("date", "?") << ".\n";
  return md.str();
}

json machine_info() {
  json m;
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      m["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  m["cores"] = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  m["memory_gb"] = round_to(double(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGESIZE) / (1 << 30), 0.1);
  std::ifstream la("/proc/loadavg");
  std::string l1;
  la >> l1;
  m["load"] = l1;
  std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  m["date"] = buf;
  return m;
}

void write_report(const json& results, const json& machine, const fs::path& out) {
  fs::create_directories(out);
  json doc;
  doc["machine"] = machine;
  doc["results"] = results;
  write_text(out / "latest.json", doc.dump(2) + "\n");
  const std::string md = markdown_table(results, machine);
  write_text(out / "latest.md", md);
  write_text(out / "latest.svg", svg_plot(results));
  std::cout << md;
}

int cmd_report(const Args& a) {
  json results = json::array();
  json machine = machine_info();
  for (const auto& p : a.positional) {
    const json j = json::parse(read_text(p));
    if (j.contains("results")) {  // a suite's latest.json: redo its table and plot
      for (const auto& r : j["results"]) results.push_back(r);
      if (j.contains("machine")) machine = j["machine"];
    } else {
      results.push_back(j);
    }
  }
  write_report(results, machine, a.get("out", "bench/results"));
  return 0;
}

// ---------------------------------------------------------------- suite

std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

fs::path self_dir() { return fs::canonical("/proc/self/exe").parent_path(); }

// Runs a shell command, stdout to `out`; returns the exit status (or -1).
int sh(const std::string& cmd, const fs::path& out) {
  const int rc = std::system((cmd + " > " + sh_quote(out.string()) + " 2> " + sh_quote(out.string() + ".err")).c_str());
  return rc == -1 ? -1 : WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

json read_json_line(const fs::path& p) {
  const std::string s = read_text(p);
  if (s.find('{') == std::string::npos) return json();
  return json::parse(s.substr(s.find('{')), nullptr, false);
}

int cmd_suite(const Args& a) {
  const std::string spec = a.get("meshes", "man:0,1,2,3;elephant:0;camel:0");
  const std::string format = a.get("format", "ply");
  const fs::path out = a.get("out", "bench/results");
  const fs::path data = a.get("data", (self_dir() / "data").string());
  const std::string repeat = a.get("repeat", "2");
  const double cap = std::stod(a.get("cgal-cap", "180"));
  const fs::path shared = a.get("shared", MESHRIG_SHARED_DIR);
  const fs::path cgal_bin = self_dir() / "cgal_skeleton";
  const bool use_cgal = !a.has("no-cgal") && fs::exists(cgal_bin);
  // --reuse-cgal all | LABEL,LABEL: CGAL numbers from an earlier run on the same mesh file.
  const std::string reuse = "," + a.get("reuse-cgal", "") + ",";
  fs::create_directories(data);
  const fs::path work = data / "runs";
  fs::create_directories(work);
  const json machine = machine_info();
  if (!use_cgal)
    std::cerr << (a.has("no-cgal") ? "CGAL peer off (--no-cgal)\n" : "CGAL peer not built (install libcgal-dev)\n");

  json results = json::array();
  std::stringstream families(spec);
  std::string fam;
  while (std::getline(families, fam, ';')) {
    const auto colon = fam.find(':');
    const std::string name = fam.substr(0, colon);
    std::vector<int> levels;
    std::stringstream ls(colon == std::string::npos ? "0" : fam.substr(colon + 1));
    for (std::string l; std::getline(ls, l, ',');) levels.push_back(std::stoi(l));
    std::vector<std::pair<double, double>> cgal_done;  // (vertices, seconds) measured so far
    for (int level : levels) {
      const std::string label = name + "-" + std::to_string(level);
      const fs::path mesh = data / (label + "." + format);
      const fs::path base = shared / "meshes" / (name + ".off");
      if (!fs::exists(mesh)) {
        std::cerr << "make " << mesh << "\n";
        if (sh(sh_quote((self_dir() / "meshrig_bench").string()) + " make " + sh_quote(base.string()) + " " +
                   std::to_string(level) + " " + sh_quote(mesh.string()),
               work / (label + ".make.json")) != 0)
          throw Error(ErrorCode::internal, "making " + mesh.string() + " failed, see " +
                                               (work / (label + ".make.json.err")).string());
      }
      json cgal;
      const fs::path cgal_json = work / (label + ".cgal.json"), cgal_skel = work / (label + ".cgal.txt");
      const bool reuse_cgal = reuse == ",all," || reuse.find("," + label + ",") != std::string::npos;
      if (use_cgal && reuse_cgal && fs::exists(cgal_json) && fs::exists(cgal_skel) &&
          fs::last_write_time(cgal_json) > fs::last_write_time(mesh)) {
        cgal = read_json_line(cgal_json);
        cgal["reused"] = true;
        cgal_done.push_back({cgal.value("vertices", 0.0), cgal.value("skeleton_seconds", 0.0)});
      } else if (use_cgal) {
        fs::remove(cgal_skel);
        const json made = read_json_line(work / (label + ".make.json"));
        const double n = made.is_object() ? made.value("vertices", 0.0) : 0.0;
        // Predict from the sizes measured so far (power law through the last two, else n^1.2)
        // and skip what would pass the cap.
        double predicted = 0;
        if (!cgal_done.empty() && n > 0) {
          const auto [n1, t1] = cgal_done.back();
          double k = 1.2;
          if (cgal_done.size() >= 2) {
            const auto [n0, t0] = cgal_done[cgal_done.size() - 2];
            if (n1 > n0 && t1 > 0 && t0 > 0) k = std::log(t1 / t0) / std::log(n1 / n0);
          }
          predicted = t1 * std::pow(n / n1, k);
        }
        if (predicted > cap) {
          cgal["skipped"] = "skipped: predicted " + fmt(predicted, 0) + " s > cap " + fmt(cap, 0) + " s";
          cgal["cap_seconds"] = cap;
          cgal["predicted_seconds"] = round_to(predicted, 1);
        } else {
          std::cerr << "cgal " << label << "\n";
          const int rc = sh("timeout " + fmt(cap, 0) + " " + sh_quote(cgal_bin.string()) + " " +
                                sh_quote(mesh.string()) + " --skeleton-out " + sh_quote(cgal_skel.string()),
                            cgal_json);
          if (rc == 0) {
            cgal = read_json_line(cgal_json);
            cgal_done.push_back({cgal.value("vertices", 0.0), cgal.value("skeleton_seconds", 0.0)});
          } else {
            fs::remove(cgal_skel);
            cgal["skipped"] = rc == 124 ? "killed at the cap of " + fmt(cap, 0) + " s" : "failed (exit " + std::to_string(rc) + ")";
            if (rc == 124) cgal["cap_seconds"] = cap;
          }
        }
        std::cerr << "  " << cgal.dump() << "\n";
      }
      std::cerr << "meshrig " << label << "\n";
      const fs::path run_json = work / (label + ".run.json");
      std::string cmd = sh_quote((self_dir() / "meshrig_bench").string()) + " run " + sh_quote(mesh.string()) +
                        " --out " + sh_quote((work / label).string()) + " --repeat " + repeat;
      if (fs::exists(cgal_skel)) cmd += " --cgal-skeleton " + sh_quote(cgal_skel.string());
      if (fs::exists(base)) cmd += " --named " + sh_quote(base.string());
      const int rc = sh(cmd, run_json);
      json r = read_json_line(run_json);
      if (!r.is_object()) {
        r = json::object();
        r["error"] = "run failed (exit " + std::to_string(rc) + "), see " + run_json.string() + ".err";
      }
      if (r.value("vertices", 0) == 0) {  // the pipeline failed before intake finished
        const json made = read_json_line(work / (label + ".make.json"));
        if (made.is_object()) r["vertices"] = made.value("vertices", 0);
      }
      r["label"] = label;
      r["family"] = name;
      r["level"] = level;
      r["format"] = format;
      if (use_cgal) r["cgal"] = cgal;
      std::cerr << "  " << (r.contains("total_seconds") ? fmt_seconds(r["total_seconds"]) + " s" : r.value("error", "?"))
                << "\n";
      results.push_back(r);
    }
  }
  write_report(results, machine, out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: meshrig_bench suite|make|run|report ... (see bench/meshrig_bench.cpp)\n";
    return 2;
  }
  const std::string cmd = argv[1];
  try {
    const Args a = parse_args(argc, argv, 2, {"no-cgal"});
    if (cmd == "suite") return cmd_suite(a);
    if (cmd == "make") return cmd_make(a);
    if (cmd == "run") return cmd_run(a);
    if (cmd == "report") return cmd_report(a);
    std::cerr << "meshrig_bench: unknown command " << cmd << "\n";
    return 2;
  } catch (const Error& e) {
    std::cerr << "meshrig_bench " << cmd << ": error [" << to_string(e.code()) << "]: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "meshrig_bench " << cmd << ": error: " << e.what() << "\n";
    return 1;
  }
}
