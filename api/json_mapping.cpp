#include "api/json_mapping.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/error.h"
#include "core/fill_holes.h"
#include "core/pipeline.h"

namespace meshrig::api {

using nlohmann::json;

const char* to_string(JobState s) {
  switch (s) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::succeeded: return "succeeded";
    case JobState::failed: return "failed";
    case JobState::canceled: return "canceled";
  }
  return "queued";
}

const char* to_string(JobKind k) { return k == JobKind::reskin ? "reskin" : "rig"; }

bool parse_job_state(const std::string& s, JobState* out) {
  for (JobState st : {JobState::queued, JobState::running, JobState::succeeded, JobState::failed,
                      JobState::canceled}) {
    if (s == to_string(st)) { *out = st; return true; }
  }
  return false;
}

bool is_terminal(JobState s) {
  return s == JobState::succeeded || s == JobState::failed || s == JobState::canceled;
}

int http_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::malformed_file:
    case ErrorCode::empty_mesh:
    case ErrorCode::open_mesh:
    case ErrorCode::non_manifold:
    case ErrorCode::multiple_components:
    case ErrorCode::non_finite:
    case ErrorCode::invalid_skeleton: return 422;
    case ErrorCode::unsupported_format: return 415;
    case ErrorCode::too_large: return 413;
    case ErrorCode::invalid_options: return 400;
    case ErrorCode::canceled: return 409;
    case ErrorCode::timeout: return 504;
    case ErrorCode::no_space: return 507;
    case ErrorCode::io_error:
    case ErrorCode::internal: return 500;
  }
  return 500;
}

int http_status(const std::string& code) {
  static const ErrorCode all[] = {
      ErrorCode::malformed_file, ErrorCode::unsupported_format, ErrorCode::empty_mesh,
      ErrorCode::too_large,      ErrorCode::open_mesh,          ErrorCode::non_manifold,
      ErrorCode::multiple_components, ErrorCode::non_finite,    ErrorCode::invalid_options,
      ErrorCode::invalid_skeleton, ErrorCode::io_error,         ErrorCode::canceled,
      ErrorCode::timeout,        ErrorCode::no_space,       ErrorCode::internal};
  for (ErrorCode c : all)
    if (code == to_string(c)) return http_status(c);
  return 500;
}

ApiError api_error(const Error& e) { return ApiError{http_status(e.code()), to_string(e.code()), e.what()}; }

std::string error_body(const std::string& code, const std::string& message) {
  json j = {{"error", {{"code", code}, {"message", message}}}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

namespace {
[[noreturn]] void bad(const std::string& msg) { throw Error(ErrorCode::invalid_options, msg); }

int int_field(const json& v, const char* name, int lo, int hi) {
  if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
    bad(std::string("options.") + name + " must be an integer in [" + std::to_string(lo) + ", " +
        std::to_string(hi) + "]");
  double x = v.get<double>();
  if (x < lo || x > hi)
    bad(std::string("options.") + name + " must be in [" + std::to_string(lo) + ", " +
        std::to_string(hi) + "], got " + v.dump());
  return static_cast<int>(x);
}
}  // namespace

JobOptions parse_options(const json& j, const JobOptions& base) {
  if (!j.is_object()) bad("options must be a JSON object");
  JobOptions o = base;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    if (k == "max_influences") {
      o.max_influences = int_field(v, "max_influences", 1, 8);
    } else if (k == "max_joints") {
      o.max_joints = int_field(v, "max_joints", 0, 1000);
    } else if (k == "detail") {
      if (!v.is_number()) bad("options.detail must be a number in [0, 1]");
      double d = v.get<double>();
      if (!(d >= 0 && d <= 1)) bad("options.detail must be in [0, 1], got " + v.dump());
      o.detail = d;
    } else if (k == "fill_holes") {
      // true: the default limit; false: off; else the limit in boundary edges.
      if (v.is_boolean())
        o.fill_holes = v.get<bool>() ? FillHolesOptions{}.max_hole_edges : 0;
      else
        o.fill_holes = int_field(v, "fill_holes", 0, kMaxHoleEdges);
      if (o.fill_holes > 0 && o.fill_holes < 3)
        bad("options.fill_holes must be 0 (off), true, or a hole size limit in [3, " +
            std::to_string(kMaxHoleEdges) + "], got " + v.dump());
    } else if (k == "up_axis") {
      std::string a = v.is_string() ? v.get<std::string>() : "";
      std::transform(a.begin(), a.end(), a.begin(), [](unsigned char c) { return std::tolower(c); });
      if (a != "y" && a != "z") bad("options.up_axis must be \"y\" or \"z\"");
      o.up_axis = a;
    } else if (k == "extraction") {
      try {  // the core knows the modes and reads "default", qem's name until session 7
        o.extraction = extraction_name(v.is_string() ? v.get<std::string>() : "");
      } catch (const Error&) {
        bad("options.extraction must be \"stable\" or \"qem\", got " + v.dump());
      }
    } else if (k == "outputs") {
      if (!v.is_array() || v.empty()) bad("options.outputs must be a non-empty array of output names");
      std::vector<std::string> want;
      for (const auto& e : v) {
        if (!e.is_string()) bad("options.outputs must hold strings");
        std::string s = e.get<std::string>();
        if (std::find(all_outputs().begin(), all_outputs().end(), s) == all_outputs().end())
          bad("options.outputs: unknown output \"" + s + "\" (skeleton.json, rig.dae, rig.glb)");
        want.push_back(s);
      }
      o.outputs.clear();
      for (const auto& s : all_outputs())
        if (std::find(want.begin(), want.end(), s) != want.end()) o.outputs.push_back(s);
    } else {
      bad("unknown option \"" + k +
          "\" (max_influences, detail, max_joints, fill_holes, up_axis, extraction, outputs)");
    }
  }
  return o;
}

JobOptions parse_options(const std::string& text, const JobOptions& base) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) bad("options is not valid JSON");
  return parse_options(j, base);
}

json options_json(const JobOptions& o) {
  return json{{"max_influences", o.max_influences}, {"detail", o.detail},
              {"max_joints", o.max_joints},         {"fill_holes", o.fill_holes},
              {"up_axis", o.up_axis},               {"extraction", o.extraction},
              {"outputs", o.outputs}};
}

std::string normalize_format(const std::string& s) {
  std::string f = s;
  std::transform(f.begin(), f.end(), f.begin(), [](unsigned char c) { return std::tolower(c); });
  return (f == "obj" || f == "off" || f == "ply" || f == "stl") ? f : "";
}

std::string format_from_name(const std::string& name) {
  auto dot = name.rfind('.');
  return dot == std::string::npos ? "" : normalize_format(name.substr(dot + 1));
}

namespace {
json ms_or_null(std::int64_t ms) { return ms > 0 ? json(ms / 1000.0) : json(nullptr); }
}  // namespace

json job_json(const Job& job, const std::string& base) {
  json j;
  std::string self = base + "/" + job.id;
  j["id"] = job.id;
  j["kind"] = to_string(job.kind);
  j["name"] = job.name;
  j["format"] = job.format.empty() ? json(nullptr) : json(job.format);
  j["state"] = to_string(job.state);
  j["stage"] = job.stage;
  j["progress"] = job.progress;
  j["options"] = options_json(job.options);
  j["created_at"] = ms_or_null(job.created_ms);
  j["started_at"] = ms_or_null(job.started_ms);
  j["finished_at"] = ms_or_null(job.finished_ms);
  json st = json::array();
  for (const auto& [name, s] : job.stage_seconds) st.push_back({{"stage", name}, {"seconds", s}});
  j["stage_seconds"] = st;
  j["error"] = job.error_code.empty()
                   ? json(nullptr)
                   : json{{"code", job.error_code}, {"message", job.error_message},
                          {"status", http_status(job.error_code)}};
  j["mesh_bytes"] = job.mesh_bytes;
  j["cached"] = job.cached;
  if (job.holes_filled >= 0)
    j["fill_holes"] = {{"holes_filled", job.holes_filled}, {"edges_filled", job.hole_edges_filled}};
  j["attempts"] = job.attempts;
  if (!job.parent_id.empty()) j["parent_id"] = job.parent_id;
  json links = {{"self", self}, {"events", self + "/events"}, {"mesh", self + "/mesh"}};
  json results = json::object();
  for (const auto& out : job.options.outputs)
    if (job.results.count(out)) results[out] = self + "/" + out;
  links["results"] = results;
  j["links"] = links;
  return j;
}

std::string stage_seconds_json(const Job& job) {
  json a = json::array();
  for (const auto& [name, s] : job.stage_seconds) a.push_back(json::array({name, s}));
  return a.dump();
}

void parse_stage_seconds(const std::string& text, Job* job) {
  job->stage_seconds.clear();
  json a = json::parse(text, nullptr, false);
  if (!a.is_array()) return;
  for (const auto& e : a)
    if (e.is_array() && e.size() == 2 && e[0].is_string() && e[1].is_number())
      job->stage_seconds.emplace_back(e[0].get<std::string>(), e[1].get<double>());
}

}  // namespace meshrig::api
