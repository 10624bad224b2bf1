#include "server/workers.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>

#include "api/json_mapping.h"
#include "api/log.h"
#include "api/test_pause.h"
#include "core/error.h"
#include "core/exports.h"
#include "core/intake.h"
#include "core/pipeline.h"

namespace meshrig::server {

using api::Job;
using api::JobState;
using Clock = std::chrono::steady_clock;

namespace {

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Overall progress 0..1 from a stage and the fraction of that stage done.
double overall(const std::string& stage, double f, double prev) {
  static const char* pipeline[] = {"decimation", "contraction", "surgery", "connectivity", "refinement",
                                   "joint_tree", "joints", "weights", "skinning"};
  constexpr int n = sizeof pipeline / sizeof pipeline[0];
  f = std::clamp(f, 0.0, 1.0);
  double v = prev;
  if (stage == "intake") v = 0.05 * f;
  else if (stage == "export") v = 0.9 + 0.1 * f;
  else
    for (int i = 0; i < n; ++i)
      if (stage == pipeline[i]) v = 0.05 + 0.85 * (i + f) / n;
  return std::max(prev, std::min(v, 1.0));
}

std::string stem_of(const std::string& name) {
  auto dot = name.rfind('.');
  return (dot == std::string::npos || dot == 0) ? name : name.substr(0, dot);
}

}  // namespace

WorkerPool::WorkerPool(Store& store, Notifier& notifier, Metrics& metrics, WorkerOptions options)
    : store_(store), notifier_(notifier), metrics_(metrics), options_(options) {}

WorkerPool::~WorkerPool() { stop(std::chrono::milliseconds(0)); }

void WorkerPool::start() {
  for (int i = 0; i < options_.workers; ++i) threads_.emplace_back([this] { loop(); });
  watchdog_ = std::thread([this] { watchdog(); });
  started_ = true;
}

void WorkerPool::push(const std::string& id) {
  if (store_.shared()) return kick();
  {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.push_back(id);
  }
  cv_.notify_one();
}

void WorkerPool::kick() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++kicks_;
  }
  cv_.notify_all();
}

std::size_t WorkerPool::depth() const {
  if (store_.shared()) return static_cast<std::size_t>(store_.count_by_state()["queued"]);
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

bool WorkerPool::cancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = running_.find(id);
  if (it == running_.end()) return false;
  int expected = none;
  it->second->reason.compare_exchange_strong(expected, by_client);
  it->second->cancel = true;
  return true;
}

std::optional<LiveProgress> WorkerPool::live(const std::string& id) const {
  std::shared_ptr<Running> r;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = running_.find(id);
    if (it == running_.end()) return std::nullopt;
    r = it->second;
  }
  std::lock_guard<std::mutex> lock(r->mu);
  return r->live;
}

void WorkerPool::stop_all(Reason why) {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [id, r] : running_) {
    int expected = none;
    r->reason.compare_exchange_strong(expected, why);
    r->cancel = true;
  }
}

void WorkerPool::stop(std::chrono::milliseconds grace) {
  {
    std::unique_lock<std::mutex> lock(mu_);
    if (threads_.empty() && !watchdog_.joinable()) return;
    stopping_ = true;
    cv_.notify_all();
    watch_cv_.notify_all();
    idle_cv_.wait_for(lock, grace, [&] { return running_.empty(); });
  }
  stop_all(by_shutdown);
  for (auto& t : threads_) t.join();
  threads_.clear();
  if (watchdog_.joinable()) watchdog_.join();
  started_ = false;
}

void WorkerPool::renew_leases() {
  std::vector<std::pair<std::string, std::shared_ptr<Running>>> jobs;
  {
    std::lock_guard<std::mutex> lock(mu_);
    jobs.assign(running_.begin(), running_.end());
  }
  for (auto& [id, r] : jobs) {
    bool cancel = false, ours = true;
    try {
      ours = store_.renew(id, &cancel);
    } catch (const std::exception& e) {
      log::warn("lease", {{"job", id}, {"message", e.what()}});  // retried at the next beat
      continue;
    }
    if (ours && !cancel) continue;
    int expected = none;
    r->reason.compare_exchange_strong(expected, ours ? by_client : by_lost_lease);
    r->cancel = true;
  }
}

void WorkerPool::watchdog() {
  auto beat = std::chrono::milliseconds(std::max(50, std::min(options_.lease_ms / 3, 1000)));
  auto next_beat = Clock::now() + beat;
  std::unique_lock<std::mutex> lock(mu_);
  while (!(stopping_ && running_.empty())) {
    watch_cv_.wait_for(lock, std::chrono::milliseconds(100));
    auto now = Clock::now();
    if (store_.shared() && now >= next_beat) {
      next_beat = now + beat;
      lock.unlock();
      renew_leases();
      lock.lock();
    }
    for (auto& [id, r] : running_) {
      if (now >= r->deadline && !r->cancel) {
        int expected = none;
        r->reason.compare_exchange_strong(expected, by_timeout);
        r->cancel = true;
      }
    }
  }
}

void WorkerPool::loop() {
  // Rigging is batch work; requests are interactive. A niced worker (and the threads the
  // pipeline starts from it, which inherit the value) yields the cores to HTTP threads.
  if (options_.nice > 0) setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), options_.nice);
  std::uint64_t seen = 0;
  auto poll = std::chrono::milliseconds(std::max(50, std::min(options_.lease_ms / 2, 1000)));
  for (;;) {
    std::string id;
    bool claimed = false;
    if (store_.shared()) {
      // Jobs come from the database, any node's: claim one, else wait for a change or the poll.
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (stopping_) return;
        seen = kicks_;
      }
      std::optional<std::string> next;
      try {
        next = store_.claim_next(now_ms());
      } catch (const std::exception& e) {
        log::error("store", {{"message", e.what()}});
      }
      std::unique_lock<std::mutex> lock(mu_);
      if (!next) {
        cv_.wait_for(lock, poll, [&] { return stopping_ || kicks_ != seen; });
        continue;
      }
      if (stopping_) {
        lock.unlock();
        if (store_.requeue(*next)) log::info("job", {{"job", *next}, {"state", "queued"}, {"reason", "shutdown"}});
        return;
      }
      id = *next;
      claimed = true;
      ++busy_;
    } else {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      ++busy_;
    }
    try {
      run(id, claimed);
    } catch (const std::exception& e) {
      log::error("worker_error", {{"job", id}, {"message", e.what()}});
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      running_.erase(id);
      --busy_;
    }
    idle_cv_.notify_all();
    cv_.notify_all();
  }
}

// claimed: claim_next() made it ours already (shared store); else it must still be queued.
void WorkerPool::run(const std::string& id, bool claimed) {
  auto rec = store_.get(id);
  if (!rec || (!claimed && rec->state != JobState::queued)) return;  // canceled or deleted while queued
  Job job = *rec;
  int prior = claimed ? job.attempts - 1 : job.attempts;  // starts before this one
  if (prior >= options_.max_attempts) {
    // It was started this often and never finished: it takes the process down. Give up.
    if (claimed || store_.claim(id, now_ms())) {
      job.state = JobState::failed;
      job.finished_ms = now_ms();
      job.error_code = "internal";
      job.error_message = "the job was interrupted " + std::to_string(prior) + " times; not retried";
      store_.finish(job);
      log::warn("job", {{"job", id}, {"state", "failed"}, {"code", job.error_code}});
      notifier_.bump();
    }
    return;
  }
  auto r = std::make_shared<Running>();
  r->deadline = Clock::now() + std::chrono::seconds(options_.job_timeout_s);
  bool give_back = false;  // claimed, but the pool is stopping
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ && !claimed) {
      queue_.push_front(id);
      return;
    }
    if (stopping_) give_back = true;
    else running_[id] = r;
  }
  if (give_back) {
    if (store_.requeue(id)) log::info("job", {{"job", id}, {"state", "queued"}, {"reason", "shutdown"}});
    return;
  }
  if (!claimed && !store_.claim(id, now_ms())) return;
  job.state = JobState::running;
  job.started_ms = now_ms();
  log::info("job", {{"job", id}, {"state", "running"}, {"kind", api::to_string(job.kind)},
                    {"name", job.name}, {"attempt", prior + 1}});
  notifier_.bump();

  auto t_start = Clock::now();
  std::string last_stage;
  Progress progress;
  progress.cancel = &r->cancel;
  progress.fn = [&](std::string_view stage_sv, double f) {
    std::string stage(stage_sv);
    api::test_pause_point(stage);
    bool changed = stage != last_stage;
    double p;
    {
      std::lock_guard<std::mutex> lock(r->mu);
      r->live.stage = stage;
      r->live.progress = p = overall(stage, f, r->live.progress);
      auto now = Clock::now();
      if (!changed && now - r->last_notify < std::chrono::milliseconds(100)) return;
      r->last_notify = now;
    }
    if (changed) {
      last_stage = stage;
      store_.set_stage(id, stage, p);
    }
    notifier_.bump();
  };

  std::vector<std::string> written;  // result blobs pinned by this run
  auto unpin_written = [&] {
    for (const auto& b : written) store_.unpin(b);
  };
  try {
    if (options_.job_delay_ms > 0) {
      auto until = Clock::now() + std::chrono::milliseconds(options_.job_delay_ms);
      while (Clock::now() < until) {
        progress.report("waiting", 1.0 - std::chrono::duration<double>(until - Clock::now()).count() /
                                             (options_.job_delay_ms / 1000.0));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    auto t0 = Clock::now();
    progress.report("intake", 0);
    Mesh mesh;
    {
      std::string bytes = store_.read_blob(job.mesh_blob);
      ReadOptions ro;
      ro.format = job.format.empty() ? MeshFormat::automatic : parse_format(job.format);
      ro.max_bytes = options_.max_upload_bytes;
      ro.max_vertices = options_.max_vertices;
      IntakeReport report;
      mesh = read_mesh_buffer(bytes, job.name, ro, &report);
      if (job.options.fill_holes != 0) {
        fill_mesh_holes(mesh, job.options.fill_holes, report, progress);
        job.holes_filled = static_cast<int>(report.holes_filled);
        job.hole_edges_filled = static_cast<int>(report.hole_edges_filled);
      }
      progress.report("intake", 0.7);
      require_riggable(diagnose(mesh, report));
    }
    progress.report("intake", 1);
    job.stage_seconds.emplace_back("intake", since(t0));

    RigOptions ro;
    ro.detail = job.options.detail;
    ro.max_joints = job.options.max_joints;
    ro.max_influences = job.options.max_influences;
    set_extraction(ro, job.options.extraction);
    ro.compute_weights = true;
    validate(ro);
    RigResult res;
    if (job.kind == api::JobKind::reskin) {
      Skeleton sk = read_skeleton_json(store_.read_blob(job.skeleton_blob));
      res = skin_mesh(mesh, sk, ro, progress);
    } else {
      res = rig_mesh(mesh, ro, progress);
    }
    for (const auto& st : res.stage_seconds) job.stage_seconds.push_back(st);

    auto t1 = Clock::now();
    ExportOptions eo;
    eo.up_axis = job.options.up_axis == "z" ? UpAxis::z : UpAxis::y;
    eo.name = stem_of(job.name);
    progress.report("export", 0);
    RigOutputs which{false, false, false};
    for (const auto& out : job.options.outputs) {
      if (out == "skeleton.json") which.json = true;
      else if (out == "rig.dae") which.dae = true;
      else which.glb = true;
    }
    const RigFiles files = write_rig_files(mesh, res.skeleton, res.weights, eo, which);
    std::size_t i = 0;
    for (const auto& out : job.options.outputs) {
      progress.report("export", 0.5 + 0.5 * double(i++) / job.options.outputs.size());  // storing
      const std::string& bytes = out == "skeleton.json" ? files.json : out == "rig.dae" ? files.dae : files.glb;
      std::string h = store_.write_blob(bytes);
      written.push_back(h);
      job.results[out] = h;
    }
    progress.report("export", 1);
    job.stage_seconds.emplace_back("export", since(t1));
    job.state = JobState::succeeded;
    job.stage = "done";
    job.progress = 1;
  } catch (const Error& e) {
    int why = r->reason.load();
    if (e.code() == ErrorCode::canceled && (why == by_shutdown || why == by_lost_lease)) {
      unpin_written();
      for (const auto& b : written) store_.collect(b);
      if (why == by_lost_lease) {  // another node has it now (or it was deleted): record nothing
        log::warn("job", {{"job", id}, {"state", "abandoned"}, {"reason", "lease_lost"}});
        notifier_.bump();
        return;
      }
      store_.requeue(id);
      log::info("job", {{"job", id}, {"state", "queued"}, {"reason", "shutdown"}});
      notifier_.bump();
      return;
    }
    job.results.clear();
    if (e.code() == ErrorCode::canceled && why == by_timeout) {
      job.state = JobState::failed;
      job.error_code = to_string(ErrorCode::timeout);
      job.error_message = "the job ran over its time limit of " + std::to_string(options_.job_timeout_s) + " s";
    } else if (e.code() == ErrorCode::canceled) {
      job.state = JobState::canceled;
      job.error_code = "canceled";
      job.error_message = "canceled by the client";
    } else {
      job.state = JobState::failed;
      job.error_code = to_string(e.code());
      job.error_message = e.what();
    }
  } catch (const std::bad_alloc&) {
    job.results.clear();
    job.state = JobState::failed;
    job.error_code = "internal";
    job.error_message = "out of memory";
  } catch (const std::exception& e) {
    job.results.clear();
    job.state = JobState::failed;
    job.error_code = "internal";
    job.error_message = e.what();
  }
  {
    std::lock_guard<std::mutex> lock(r->mu);
    if (job.state != JobState::succeeded) job.stage = r->live.stage;
    if (job.state != JobState::succeeded) job.progress = r->live.progress;
  }
  job.finished_ms = now_ms();
  double seconds = since(t_start);
  bool kept = store_.finish(job);
  unpin_written();
  if (!kept || job.state != JobState::succeeded)
    for (const auto& b : written) store_.collect(b);
  if (kept) {
    metrics_.job_finished(api::to_string(job.state), seconds);
    nlohmann::ordered_json f = {{"job", id}, {"state", api::to_string(job.state)}, {"seconds", seconds}};
    if (!job.error_code.empty()) {
      f["code"] = job.error_code;
      f["message"] = job.error_message;
    }
    log::info("job", f);
  }
  notifier_.bump();
}

}  // namespace meshrig::server
