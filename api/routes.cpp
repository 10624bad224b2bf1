#include "api/routes.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "api/json_mapping.h"
#include "api/test_pause.h"
#include "core/error.h"
#include "core/exports.h"

namespace meshrig::api {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kJobs = "/api/v1/jobs";
constexpr std::size_t kMaxOptionsBytes = 64 << 10;

HttpResponse json_response(int status, const json& j) {
  HttpResponse r;
  r.status = status;
  r.body = j.dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

bool valid_id(const std::string& id) {
  return id.size() == 32 && std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// Splits "/a/b/c" into {"a","b","c"}.
std::vector<std::string> segments(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '/') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// A display name: the last path component, printable ASCII, at most 200 characters.
std::string clean_name(const std::string& raw) {
  std::string s = raw;
  auto slash = s.find_last_of("/\\");
  if (slash != std::string::npos) s = s.substr(slash + 1);
  std::string out;
  for (char c : s)
    if (c >= 0x20 && c < 0x7f && c != '"') out += c;
  if (out.size() > 200) out.resize(200);
  if (out.empty() || out == "." || out == "..") out = "mesh";
  return out;
}

// A file name safe for Content-Disposition.
std::string file_stem(const std::string& name) {
  std::string stem = name;
  auto dot = stem.rfind('.');
  if (dot != std::string::npos && dot > 0) stem = stem.substr(0, dot);
  std::string out;
  for (char c : stem)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return out.empty() ? "mesh" : out;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  std::size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

HttpResponse method_not_allowed(const std::string& allow) {
  HttpResponse r = error_response(405, "method_not_allowed", "allowed: " + allow);
  r.headers.emplace_back("Allow", allow);
  return r;
}

const char* content_type_for(const std::string& path) {
  static const std::pair<const char*, const char*> types[] = {
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},         {".map", "application/json"},
      {".svg", "image/svg+xml"},             {".png", "image/png"},
      {".jpg", "image/jpeg"},                {".jpeg", "image/jpeg"},
      {".ico", "image/x-icon"},              {".wasm", "application/wasm"},
      {".glb", "model/gltf-binary"},         {".gltf", "model/gltf+json"},
      {".txt", "text/plain; charset=utf-8"}, {".woff2", "font/woff2"},
      {".off", "application/octet-stream"},  {".obj", "model/obj"}};
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const auto& [e, t] : types)
    if (ext == e) return t;
  return "application/octet-stream";
}

}  // namespace

HttpResponse error_response(int status, const std::string& code, const std::string& message) {
  HttpResponse r;
  r.status = status;
  r.body = error_body(code, message);
  return r;
}

HttpResponse error_response(const ApiError& e) {
  HttpResponse r = error_response(e.status, e.code, e.message);
  if (e.retry_after_s > 0) r.headers.emplace_back("Retry-After", std::to_string(e.retry_after_s));
  return r;
}

Router::Router(Service& service, RouteOptions options) : service_(service), options_(std::move(options)) {
  if (!options_.web_root.empty()) {
    std::error_code ec;
    fs::path p = fs::canonical(options_.web_root, ec);
    if (!ec && fs::is_directory(p, ec)) web_root_canonical_ = p.string();
  }
}

bool Router::authorized(const HttpRequest& request) const {
  if (options_.api_key.empty()) return true;
  std::string h = request.header("Authorization");
  const std::string prefix = "Bearer ";
  if (h.size() < prefix.size() || !std::equal(prefix.begin(), prefix.end(), h.begin(), [](char a, char b) {
        return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
      }))
    return false;
  return constant_time_equal(h.substr(prefix.size()), options_.api_key);
}

HttpResponse Router::handle(HttpRequest& request) {
  HttpResponse r;
  try {
    r = route(request);
  } catch (const ApiError& e) {
    r = error_response(e);
  } catch (const Error& e) {
    r = error_response(api_error(e));
  }
  if (!options_.cors_origin.empty()) {
    r.headers.emplace_back("Access-Control-Allow-Origin", options_.cors_origin);
    r.headers.emplace_back("Access-Control-Expose-Headers", "Location, Retry-After, Content-Disposition");
    if (options_.cors_origin != "*") r.headers.emplace_back("Vary", "Origin");
  }
  return r;
}

HttpResponse Router::route(HttpRequest& q) {
  const std::string& m = q.method;
  bool get = m == "GET" || m == "HEAD";
  if (m == "OPTIONS") {
    if (options_.cors_origin.empty()) return error_response(405, "method_not_allowed", "CORS is not enabled");
    HttpResponse r;
    r.status = 204;
    r.headers.emplace_back("Access-Control-Allow-Methods", "GET, POST, PUT, DELETE, OPTIONS");
    r.headers.emplace_back("Access-Control-Allow-Headers", "Authorization, Content-Type");
    r.headers.emplace_back("Access-Control-Max-Age", "600");
    return r;
  }
  if (q.path == "/healthz") {
    if (!get) return method_not_allowed("GET");
    return json_response(200, {{"status", "ok"}});
  }
  if (q.path == "/readyz") {
    if (!get) return method_not_allowed("GET");
    if (!service_.ready()) {
      HttpResponse r = error_response(503, "not_ready", "the service is starting or shutting down");
      r.headers.emplace_back("Retry-After", "5");
      return r;
    }
    return json_response(200, {{"status", "ready"}});
  }
  if (q.path == "/metrics") {
    if (!get) return method_not_allowed("GET");
    HttpResponse r;
    r.content_type = "text/plain; version=0.0.4; charset=utf-8";
    r.body = service_.metrics_text();
    return r;
  }
  auto seg = segments(q.path);
  if (seg.empty() || seg[0] != "api") {
    if (!get) return method_not_allowed("GET");
    return static_file(q);
  }
  if (!authorized(q)) {
    HttpResponse r = error_response(401, "unauthorized", "missing or wrong API key (Authorization: Bearer KEY)");
    r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"meshrig\"");
    return r;
  }
  if (seg.size() < 3 || seg[1] != "v1" || seg[2] != "jobs")
    return error_response(404, "not_found", "no such endpoint: " + q.path);
  if (seg.size() == 3) {
    if (m == "POST") return create_job(q);
    if (get) return list_jobs(q);
    return method_not_allowed("GET, POST");
  }
  const std::string& id = seg[3];
  if (!valid_id(id)) return error_response(404, "not_found", "no job " + id.substr(0, 64));
  if (seg.size() == 4) {
    if (get) return get_job(id);
    if (m == "DELETE") return delete_job(id);
    return method_not_allowed("GET, DELETE");
  }
  if (seg.size() == 5) {
    const std::string& what = seg[4];
    if (what == "events") return get ? events(id) : method_not_allowed("GET");
    if (what == "cancel") return m == "POST" ? cancel_job(id) : method_not_allowed("POST");
    if (what == "skeleton") return m == "PUT" ? put_skeleton(q, id) : method_not_allowed("PUT");
    if (what == "skeleton.json" || what == "rig.dae" || what == "rig.glb" || what == "mesh")
      return get ? download(id, what) : method_not_allowed("GET");
  }
  return error_response(404, "not_found", "no such endpoint: " + q.path);
}

HttpResponse Router::create_job(HttpRequest& q) {
  if (!service_.ready()) {
    HttpResponse r = error_response(503, "not_ready", "the service is starting or shutting down");
    r.headers.emplace_back("Retry-After", "5");
    return r;
  }
  service_.check_capacity();
  NewJob nj;
  std::string fmt_param = q.param("format").value_or("");
  if (!fmt_param.empty()) {
    nj.format = normalize_format(fmt_param);
    if (nj.format.empty())
      return error_response(415, "unsupported_format",
                            "unknown format '" + fmt_param.substr(0, 32) + "' (obj, off, ply, stl)");
  }
  std::string name = q.param("name").value_or("");
  auto declared = q.content_length();
  if (declared && *declared > options_.max_upload_bytes) {
    HttpResponse r = error_response(413, "too_large",
                                    "upload of " + std::to_string(*declared) + " bytes is over the limit of " +
                                        std::to_string(options_.max_upload_bytes) + " bytes");
    r.close = true;
    return r;
  }

  std::unique_ptr<BlobWriter> blob = service_.new_blob();
  const std::uint64_t limit = options_.max_upload_bytes;
  const std::uint64_t drain_cap = limit + (16ull << 20);
  std::uint64_t total = 0;
  bool over = false, disk_error = false, have_mesh = false, dup_mesh = false;
  std::string options_text, bad_field;
  // A client that trickles its body (a byte a second) is cut off at the deadline.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(options_.upload_timeout_s);
  bool timed_out = false;
  auto late = [&] { return timed_out = timed_out || std::chrono::steady_clock::now() > deadline; };
  bool ok;
  if (q.is_multipart()) {
    enum { none, mesh, options, other } cur = none;
    ok = q.read_multipart(
        [&](const PartHeader& p) {
          if (p.name == "mesh") {
            if (have_mesh) dup_mesh = true;
            cur = have_mesh ? other : mesh;
            have_mesh = true;
            if (name.empty()) name = p.filename;
            if (nj.format.empty() && fmt_param.empty()) nj.format = format_from_name(p.filename);
          } else if (p.name == "options") {
            cur = options;
          } else {
            cur = other;
            if (bad_field.empty()) bad_field = p.name.substr(0, 64);
          }
          return true;
        },
        [&](const char* d, std::size_t n) {
          total += n;
          if (total > limit) over = true;
          if (over) return total <= drain_cap;
          if (late()) return false;
          if (cur == mesh) {
            if (!blob->write(d, n)) { disk_error = true; return false; }
            test_pause_point("upload");
          } else if (cur == options) {
            if (options_text.size() + n > kMaxOptionsBytes) { bad_field = "options (over 64 KiB)"; return true; }
            options_text.append(d, n);
          }
          return true;
        });
  } else {
    have_mesh = true;
    ok = q.read_body([&](const char* d, std::size_t n) {
      total += n;
      if (total > limit) over = true;
      if (over) return total <= drain_cap;
      if (late()) return false;
      if (!blob->write(d, n)) { disk_error = true; return false; }
      test_pause_point("upload");
      return true;
    });
  }
  if (over) {
    HttpResponse r = error_response(413, "too_large", "upload is over the limit of " + std::to_string(limit) + " bytes");
    r.close = true;
    return r;
  }
  if (timed_out) {
    HttpResponse r = error_response(408, "request_timeout", "the upload did not arrive within " +
                                                                std::to_string(options_.upload_timeout_s) + " s");
    r.close = true;
    return r;
  }
  if (disk_error) return error_response(507, "no_space", "cannot store the upload: the disk is full");
  if (!ok) return error_response(400, "bad_request", "the upload was not received completely");
  if (!bad_field.empty()) return error_response(400, "bad_request", "unexpected form field '" + bad_field + "' (mesh, options)");
  if (dup_mesh) return error_response(400, "bad_request", "more than one 'mesh' part");
  if (!have_mesh) return error_response(400, "bad_request", "multipart upload without a 'mesh' part");
  if (blob->size() == 0) return error_response(400, "bad_request", "empty upload");
  if (!options_text.empty()) nj.options = parse_options(options_text);
  // Options may also come as query parameters (raw uploads).
  json qopts = json::object();
  for (const char* k : {"max_influences", "detail", "max_joints", "fill_holes"}) {
    if (auto v = q.param(k)) {
      json parsed = json::parse(*v, nullptr, false);
      if (parsed.is_discarded() ||
          !(parsed.is_number() || (parsed.is_boolean() && std::string(k) == "fill_holes")))
        throw Error(ErrorCode::invalid_options, std::string("options.") + k + " must be a number");
      qopts[k] = parsed;
    }
  }
  if (auto v = q.param("up_axis")) qopts["up_axis"] = *v;
  if (auto v = q.param("extraction")) qopts["extraction"] = *v;
  if (auto v = q.param("outputs")) {
    json arr = json::array();
    std::stringstream ss(*v);
    std::string item;
    while (std::getline(ss, item, ',')) arr.push_back(item);
    qopts["outputs"] = arr;
  }
  if (!qopts.empty()) nj.options = parse_options(qopts, nj.options);

  nj.name = clean_name(name.empty() ? (nj.format.empty() ? "mesh" : "mesh." + nj.format) : name);
  if (nj.format.empty()) nj.format = format_from_name(nj.name);
  nj.mesh_bytes = blob->size();
  nj.mesh_blob = blob->commit();  // durable from here: a 202 means the upload is on disk
  const std::string mesh_blob = nj.mesh_blob;
  Job job;
  try {
    job = service_.submit(std::move(nj));
  } catch (...) {
    service_.drop_blob(mesh_blob);
    throw;
  }
  HttpResponse r = json_response(202, job_json(job));
  r.headers.emplace_back("Location", std::string(kJobs) + "/" + job.id);
  return r;
}

HttpResponse Router::list_jobs(HttpRequest& q) {
  int limit = 50;
  if (auto v = q.param("limit")) {
    char* end = nullptr;
    long x = std::strtol(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || x < 1 || x > 500)
      return error_response(400, "bad_request", "limit must be an integer in [1, 500]");
    limit = static_cast<int>(x);
  }
  std::optional<std::int64_t> cursor;
  if (auto v = q.param("cursor")) {
    char* end = nullptr;
    long long x = std::strtoll(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || x < 0) return error_response(400, "bad_request", "cursor is not valid");
    cursor = x;
  }
  std::optional<JobState> state;
  if (auto v = q.param("state")) {
    JobState s;
    if (!parse_job_state(*v, &s))
      return error_response(400, "bad_request", "state must be queued, running, succeeded, failed or canceled");
    state = s;
  }
  JobPage page = service_.list(limit, cursor, state);
  json jobs = json::array();
  for (const auto& j : page.jobs) jobs.push_back(job_json(j));
  json out = {{"jobs", jobs}};
  if (page.next_cursor) {
    std::string next = std::string(kJobs) + "?limit=" + std::to_string(limit) +
                       "&cursor=" + std::to_string(*page.next_cursor);
    if (state) next += std::string("&state=") + to_string(*state);
    out["next_cursor"] = std::to_string(*page.next_cursor);
    out["next"] = next;
  } else {
    out["next_cursor"] = nullptr;
    out["next"] = nullptr;
  }
  return json_response(200, out);
}

HttpResponse Router::get_job(const std::string& id) {
  auto job = service_.get(id);
  if (!job) return error_response(404, "not_found", "no job " + id);
  return json_response(200, job_json(*job));
}

HttpResponse Router::delete_job(const std::string& id) {
  if (!service_.remove(id)) return error_response(404, "not_found", "no job " + id);
  HttpResponse r;
  r.status = 204;
  return r;
}

HttpResponse Router::cancel_job(const std::string& id) {
  if (!service_.cancel(id)) return error_response(404, "not_found", "no job " + id);
  auto job = service_.get(id);
  if (!job) return error_response(404, "not_found", "no job " + id);
  return json_response(200, job_json(*job));
}

HttpResponse Router::events(const std::string& id) {
  auto job = service_.get(id);
  if (!job) return error_response(404, "not_found", "no job " + id);
  struct State {
    std::uint64_t seen = 0;
    std::string last;
    bool done = false;
    std::chrono::steady_clock::time_point last_write = std::chrono::steady_clock::now();
  };
  auto st = std::make_shared<State>();
  Service* svc = &service_;
  HttpResponse r;
  r.content_type = "text/event-stream";
  r.stream = [st, svc, id](const std::function<bool(std::string_view)>& write) {
    if (st->done) return false;
    if (!st->last.empty()) st->seen = svc->wait_change(st->seen, std::chrono::milliseconds(1000));
    auto j = svc->get(id);
    if (!j) {
      st->done = true;
      write("event: deleted\ndata: {\"id\":\"" + id + "\"}\n\n");
      return false;
    }
    std::string data = job_json(*j).dump();
    auto now = std::chrono::steady_clock::now();
    if (data != st->last) {
      bool first = st->last.empty();
      st->last = data;
      std::string msg = (first ? std::string("retry: 2000\n") : std::string()) + "event: job\ndata: " + data + "\n\n";
      if (!write(msg)) return false;
      st->last_write = now;
      if (is_terminal(j->state)) { st->done = true; return false; }
    } else if (now - st->last_write > std::chrono::seconds(15)) {
      if (!write(": keep-alive\n\n")) return false;
      st->last_write = now;
    }
    return !svc->stopping();
  };
  return r;
}

HttpResponse Router::download(const std::string& id, const std::string& what) {
  auto job = service_.get(id);
  if (!job) return error_response(404, "not_found", "no job " + id);
  HttpResponse r;
  std::string stem = file_stem(job->name);
  std::string blob;
  if (what == "mesh") {
    blob = job->mesh_blob;
    r.content_type = job->format == "obj" ? "model/obj" : job->format == "stl" ? "model/stl" : "application/octet-stream";
    r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + clean_name(job->name) + "\"");
  } else {
    if (job->state == JobState::failed)
      return error_response(http_status(job->error_code), job->error_code, job->error_message);
    if (job->state == JobState::canceled) return error_response(409, "canceled", "job " + id + " was canceled");
    if (job->state != JobState::succeeded)
      return error_response(409, "not_finished", std::string("job ") + id + " is " + to_string(job->state));
    auto it = job->results.find(what);
    if (it == job->results.end())
      return error_response(404, "not_found", "job " + id + " has no " + what + " (not in options.outputs)");
    blob = it->second;
    if (what == "skeleton.json") {
      r.content_type = "application/json";
      r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + stem + ".skeleton.json\"");
    } else if (what == "rig.dae") {
      r.content_type = "model/vnd.collada+xml";
      r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + stem + ".dae\"");
    } else {
      r.content_type = "model/gltf-binary";
      r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + stem + ".glb\"");
    }
  }
  r.body = service_.read_blob(blob);
  r.headers.emplace_back("ETag", "\"" + blob + "\"");
  r.headers.emplace_back("Cache-Control", "private, max-age=0");
  return r;
}

HttpResponse Router::put_skeleton(HttpRequest& q, const std::string& id) {
  if (!service_.ready()) {
    HttpResponse r = error_response(503, "not_ready", "the service is starting or shutting down");
    r.headers.emplace_back("Retry-After", "5");
    return r;
  }
  auto parent = service_.get(id);
  if (!parent) return error_response(404, "not_found", "no job " + id);
  service_.check_capacity();
  auto declared = q.content_length();
  if (declared && *declared > options_.max_upload_bytes) {
    HttpResponse r = error_response(413, "too_large", "skeleton is over the upload limit");
    r.close = true;
    return r;
  }
  std::string body;
  bool over = false;
  bool ok = q.read_body([&](const char* d, std::size_t n) {
    if (body.size() + n > options_.max_upload_bytes) { over = true; return false; }
    body.append(d, n);
    return true;
  });
  if (over) {
    HttpResponse r = error_response(413, "too_large", "skeleton is over the upload limit");
    r.close = true;
    return r;
  }
  if (!ok) return error_response(400, "bad_request", "the body was not received completely");
  if (body.empty()) return error_response(400, "bad_request", "empty body: send a skeleton JSON");
  read_skeleton_json(body);  // cheap: a parse and tree check; throws invalid_skeleton (422)
  NewJob nj;
  nj.kind = JobKind::reskin;
  nj.name = parent->name;
  nj.format = parent->format;
  nj.options = parent->options;
  if (auto v = q.param("max_influences")) nj.options = parse_options(json{{"max_influences", json::parse(*v, nullptr, false)}}, nj.options);
  nj.mesh_blob = parent->mesh_blob;
  nj.mesh_bytes = parent->mesh_bytes;
  nj.skeleton_json = std::move(body);
  nj.parent_id = id;
  Job job = service_.submit(std::move(nj));
  HttpResponse r = json_response(202, job_json(job));
  r.headers.emplace_back("Location", std::string(kJobs) + "/" + job.id);
  return r;
}

HttpResponse Router::static_file(const HttpRequest& q) {
  if (web_root_canonical_.empty()) return error_response(404, "not_found", "no such path: " + q.path.substr(0, 200));
  std::string rel;
  for (const auto& s : segments(q.path)) {
    if (s == "." || s == ".." || s[0] == '.' || s.find('\\') != std::string::npos ||
        s.find('\0') != std::string::npos)
      return error_response(404, "not_found", "no such path");
    rel += "/" + s;
  }
  fs::path p = fs::path(web_root_canonical_) / rel.substr(rel.empty() ? 0 : 1);
  std::error_code ec;
  if (fs::is_directory(p, ec)) p /= "index.html";
  fs::path c = fs::canonical(p, ec);
  const std::string& root = web_root_canonical_;
  if (ec || !fs::is_regular_file(c, ec) || c.string().compare(0, root.size(), root) != 0 ||
      (c.string().size() > root.size() && c.string()[root.size()] != '/'))
    return error_response(404, "not_found", "no such path: " + q.path.substr(0, 200));
  std::ifstream in(c, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  if (!in && !in.eof()) return error_response(500, "io_error", "cannot read a static file");
  HttpResponse r;
  r.content_type = content_type_for(c.string());
  r.body = os.str();
  r.headers.emplace_back("Cache-Control", c.filename() == "index.html" ? "no-cache" : "public, max-age=300");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  return r;
}

}  // namespace meshrig::api
