#include "server/service.h"

#include <nlohmann/json.hpp>

#include "api/json_mapping.h"
#include "api/log.h"
#include "core/error.h"
#include "server/hash.h"

namespace meshrig::server {

using api::ApiError;
using api::Job;
using api::JobState;

namespace {
std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
constexpr const char* kResultVersion = "meshrig-0.1.0";  // bump when results change for equal inputs
}  // namespace

JobService::JobService(Store& store, WorkerPool& pool, Notifier& notifier, Metrics& metrics,
                       std::size_t queue_capacity)
    : store_(store), pool_(pool), notifier_(notifier), metrics_(metrics), capacity_(queue_capacity) {}

void JobService::check_capacity() const {
  std::size_t depth = pool_.depth();
  if (depth >= capacity_) {
    int workers = std::max(1, pool_.size());
    int retry = static_cast<int>(std::min<std::size_t>(600, 1 + depth / static_cast<std::size_t>(workers)));
    throw ApiError{429, "queue_full",
                   "the queue holds " + std::to_string(depth) + " jobs (capacity " + std::to_string(capacity_) +
                       "); retry later",
                   retry};
  }
}

void JobService::drop_blob(const std::string& sha256) {
  store_.unpin(sha256);
  store_.collect(sha256);
}

std::string JobService::cache_key(const Job& j) {
  std::string stem = j.name;
  auto dot = stem.rfind('.');
  if (dot != std::string::npos && dot > 0) stem = stem.substr(0, dot);
  nlohmann::json k = {{"v", kResultVersion},      {"kind", api::to_string(j.kind)},
                      {"mesh", j.mesh_blob},      {"skeleton", j.skeleton_blob},
                      {"format", j.format},       {"name", stem},
                      {"options", api::options_json(j.options)}};
  return sha256_hex(k.dump());
}

Job JobService::submit(api::NewJob nj) {
  check_capacity();
  Job j;
  j.id = random_id();
  j.kind = nj.kind;
  j.name = nj.name;
  j.format = nj.format;
  j.options = nj.options;
  j.mesh_blob = nj.mesh_blob;
  j.mesh_bytes = static_cast<std::int64_t>(nj.mesh_bytes);
  j.parent_id = nj.parent_id;
  j.created_ms = now_ms();
  j.state = JobState::queued;
  std::vector<std::string> pinned;
  if (nj.kind == api::JobKind::reskin) {
    store_.pin(nj.mesh_blob);  // the parent's mesh must survive the parent's deletion
    pinned.push_back(nj.mesh_blob);
    j.skeleton_blob = store_.write_blob(nj.skeleton_json);
    pinned.push_back(j.skeleton_blob);
  } else {
    pinned.push_back(nj.mesh_blob);  // pinned by the BlobWriter's commit
  }
  j.cache_key = cache_key(j);
  auto release = [&] {
    for (const auto& b : pinned) store_.unpin(b);
  };
  try {
    if (auto hit = store_.find_cached(j.cache_key)) {
      j.state = JobState::succeeded;
      j.stage = "done";
      j.progress = 1;
      j.started_ms = j.finished_ms = j.created_ms;
      j.stage_seconds = hit->stage_seconds;
      j.results = hit->results;
      j.holes_filled = hit->holes_filled;
      j.hole_edges_filled = hit->hole_edges_filled;
      j.cached = true;
      store_.insert(j);
      release();
      metrics_.cache_hit();
      metrics_.upload(nj.mesh_bytes);
      log::info("job", {{"job", j.id}, {"state", "succeeded"}, {"cached_from", hit->id}, {"name", j.name}});
      notifier_.bump();
      return j;
    }
    store_.insert(j);
  } catch (...) {
    release();
    throw;
  }
  release();
  metrics_.upload(nj.mesh_bytes);
  pool_.push(j.id);
  log::info("job", {{"job", j.id}, {"state", "queued"}, {"kind", api::to_string(j.kind)}, {"name", j.name},
                    {"bytes", j.mesh_bytes}});
  notifier_.bump();
  return j;
}

void JobService::overlay(Job* j) const {
  if (j->state != JobState::running) return;
  if (auto live = pool_.live(j->id)) {
    if (!live->stage.empty()) j->stage = live->stage;
    j->progress = live->progress;
  }
}

std::optional<Job> JobService::get(const std::string& id) const {
  auto j = store_.get(id);
  if (j) overlay(&*j);
  return j;
}

api::JobPage JobService::list(int limit, std::optional<std::int64_t> cursor,
                              std::optional<JobState> state) const {
  api::JobPage p = store_.list(limit, cursor, state);
  for (auto& j : p.jobs) overlay(&j);
  return p;
}

bool JobService::cancel(const std::string& id) {
  auto j = store_.get(id);
  if (!j) return false;
  if (j->state == JobState::queued && store_.cancel_queued(id, now_ms())) {
    log::info("job", {{"job", id}, {"state", "canceled"}});
    notifier_.bump();
    return true;
  }
  // Running: the worker records `canceled` within a second (on another node: at its next lease renewal).
  if (!pool_.cancel(id) && store_.shared()) store_.request_cancel(id);
  return true;
}

bool JobService::remove(const std::string& id) {
  if (!store_.get(id)) return false;
  pool_.cancel(id);
  bool removed = store_.remove(id);
  if (removed) log::info("job", {{"job", id}, {"state", "deleted"}});
  notifier_.bump();
  return removed;
}

std::string JobService::read_blob(const std::string& sha256) const {
  try {
    return store_.read_blob(sha256);
  } catch (const Error& e) {
    log::error("blob", {{"blob", sha256}, {"message", e.what()}});
    throw ApiError{500, "io_error", e.what()};
  }
}

std::uint64_t JobService::wait_change(std::uint64_t seen, std::chrono::milliseconds timeout) const {
  return notifier_.wait(seen, timeout);
}

std::string JobService::metrics_text() const {
  std::string o;
  o += "# HELP meshrig_jobs Jobs in the store, by state.\n# TYPE meshrig_jobs gauge\n";
  for (const auto& [state, n] : store_.count_by_state())
    o += "meshrig_jobs{state=\"" + state + "\"} " + std::to_string(n) + "\n";
  o += "# HELP meshrig_queue_depth Jobs waiting for a worker.\n# TYPE meshrig_queue_depth gauge\n";
  o += "meshrig_queue_depth " + std::to_string(pool_.depth()) + "\n";
  o += "# HELP meshrig_queue_capacity Queue capacity (429 beyond).\n# TYPE meshrig_queue_capacity gauge\n";
  o += "meshrig_queue_capacity " + std::to_string(capacity_) + "\n";
  o += "# HELP meshrig_workers Worker threads.\n# TYPE meshrig_workers gauge\n";
  o += "meshrig_workers " + std::to_string(pool_.size()) + "\n";
  o += "# HELP meshrig_workers_busy Workers running a job.\n# TYPE meshrig_workers_busy gauge\n";
  o += "meshrig_workers_busy " + std::to_string(pool_.busy()) + "\n";
  o += "# HELP meshrig_ready 1 when the service takes jobs.\n# TYPE meshrig_ready gauge\n";
  o += std::string("meshrig_ready ") + (ready() ? "1" : "0") + "\n";
  metrics_.render(&o);
  return o;
}

}  // namespace meshrig::server
