#include "server/sqlite_store.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>

#include <nlohmann/json.hpp>

#include "api/json_mapping.h"
#include "core/error.h"
#include "server/hash.h"

namespace meshrig::server {

namespace fs = std::filesystem;
using api::Job;
using api::JobState;

namespace {

[[noreturn]] void io_fail(const std::string& msg) { throw Error(ErrorCode::io_error, msg); }
// A prepared statement, finalized on scope exit.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      io_fail(std::string("sqlite prepare: ") + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  bool step() {  // true: a row
    int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    if (rc == SQLITE_FULL) throw Error(ErrorCode::no_space, "sqlite: the disk is full");
    io_fail(std::string("sqlite: ") + sqlite3_errmsg(db_));
  }
  void run() { step(); }
  std::string text(int c) const {
    const unsigned char* t = sqlite3_column_text(s_, c);
    return t ? std::string(reinterpret_cast<const char*>(t), static_cast<std::size_t>(sqlite3_column_bytes(s_, c)))
             : std::string();
  }
  std::int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
  double real(int c) const { return sqlite3_column_double(s_, c); }
  int changes() const { return sqlite3_changes(db_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

// Versioned migrations: kMigrations[i] takes the schema from version i to i + 1. Never edit
// one that has shipped; append a new one. Version 1 is idempotent (it predates the table).
const char* kMigrations[] = {R"sql(
CREATE TABLE IF NOT EXISTS jobs(
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  name TEXT NOT NULL,
  format TEXT NOT NULL,
  options TEXT NOT NULL,
  state TEXT NOT NULL,
  stage TEXT NOT NULL DEFAULT '',
  progress REAL NOT NULL DEFAULT 0,
  created_ms INTEGER NOT NULL,
  started_ms INTEGER NOT NULL DEFAULT 0,
  finished_ms INTEGER NOT NULL DEFAULT 0,
  stage_seconds TEXT NOT NULL DEFAULT '[]',
  error_code TEXT NOT NULL DEFAULT '',
  error_message TEXT NOT NULL DEFAULT '',
  mesh_blob TEXT NOT NULL,
  mesh_bytes INTEGER NOT NULL,
  skeleton_blob TEXT NOT NULL DEFAULT '',
  parent_id TEXT NOT NULL DEFAULT '',
  cache_key TEXT NOT NULL,
  cached INTEGER NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state, seq);
CREATE INDEX IF NOT EXISTS jobs_cache ON jobs(cache_key);
CREATE INDEX IF NOT EXISTS jobs_mesh ON jobs(mesh_blob);
CREATE INDEX IF NOT EXISTS jobs_skeleton ON jobs(skeleton_blob);
CREATE TABLE IF NOT EXISTS results(
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  blob TEXT NOT NULL,
  PRIMARY KEY(job_id, name));
CREATE INDEX IF NOT EXISTS results_blob ON results(blob);
)sql",
                             // 2: what hole filling closed (-1: it did not run).
                             R"sql(
ALTER TABLE jobs ADD COLUMN holes_filled INTEGER NOT NULL DEFAULT -1;
ALTER TABLE jobs ADD COLUMN hole_edges_filled INTEGER NOT NULL DEFAULT 0;
)sql"};

const char* kColumns =
    "id, kind, name, format, options, state, stage, progress, created_ms, started_ms, finished_ms, "
    "stage_seconds, error_code, error_message, mesh_blob, mesh_bytes, skeleton_blob, parent_id, "
    "cache_key, cached, attempts, seq, holes_filled, hole_edges_filled";

Job row_to_job(const Stmt& s) {
  Job j;
  j.id = s.text(0);
  j.kind = s.text(1) == "reskin" ? api::JobKind::reskin : api::JobKind::rig;
  j.name = s.text(2);
  j.format = s.text(3);
  try {
    j.options = api::parse_options(s.text(4));
  } catch (const Error&) {
  }
  api::parse_job_state(s.text(5), &j.state);
  j.stage = s.text(6);
  j.progress = s.real(7);
  j.created_ms = s.i64(8);
  j.started_ms = s.i64(9);
  j.finished_ms = s.i64(10);
  api::parse_stage_seconds(s.text(11), &j);
  j.error_code = s.text(12);
  j.error_message = s.text(13);
  j.mesh_blob = s.text(14);
  j.mesh_bytes = s.i64(15);
  j.skeleton_blob = s.text(16);
  j.parent_id = s.text(17);
  j.cache_key = s.text(18);
  j.cached = s.i64(19) != 0;
  j.attempts = static_cast<int>(s.i64(20));
  j.holes_filled = static_cast<int>(s.i64(22));
  j.hole_edges_filled = static_cast<int>(s.i64(23));
  return j;
}

void load_results(sqlite3* db, Job* j) {
  Stmt s(db, "SELECT name, blob FROM results WHERE job_id = ?");
  s.bind(1, j->id);
  while (s.step()) j->results[s.text(0)] = s.text(1);
}

}  // namespace

SqliteStore::SqliteStore(const fs::path& data_dir) : dir_(data_dir), blobs_(data_dir) {
  fs::path db = dir_ / "meshrig.db";
  if (sqlite3_open_v2(db.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    io_fail("cannot open " + db.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  exec("PRAGMA foreign_keys=ON");
  migrate();
  if (sqlite3_open_v2(db.c_str(), &rdb_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK)
    io_fail("cannot open " + db.string() + " for reading");
  sqlite3_busy_timeout(rdb_, 5000);
  sqlite3_exec(rdb_, "PRAGMA query_only=1", nullptr, nullptr, nullptr);
}

void SqliteStore::migrate() {
  exec("BEGIN IMMEDIATE");
  try {
    exec("CREATE TABLE IF NOT EXISTS schema_version(version INTEGER NOT NULL)");
    Stmt v(db_, "SELECT COALESCE(MAX(version), 0) FROM schema_version");
    int current = v.step() ? static_cast<int>(v.i64(0)) : 0;
    constexpr int latest = static_cast<int>(sizeof kMigrations / sizeof kMigrations[0]);
    if (current > latest) io_fail("the store's schema version " + std::to_string(current) + " is newer than this meshrig (" + std::to_string(latest) + ")");
    for (int i = current; i < latest; ++i) {
      exec(kMigrations[i]);
      Stmt s(db_, "INSERT INTO schema_version(version) VALUES(?)");
      s.bind(1, static_cast<std::int64_t>(i + 1));
      s.run();
    }
    exec("COMMIT");
    schema_version_ = std::max(current, latest);
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

SqliteStore::~SqliteStore() {
  if (rdb_) sqlite3_close(rdb_);
  if (db_) sqlite3_close(db_);
}

void SqliteStore::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "?";
    sqlite3_free(err);
    io_fail("sqlite: " + msg);
  }
}

std::unique_ptr<api::BlobWriter> SqliteStore::new_blob() {
  return blobs_.writer([this](const std::string& h) { pin(h); }, [this](const std::string& h) { unpin(h); });
}

std::string SqliteStore::write_blob(std::string_view bytes) {
  return blobs_.write(
      bytes, [this](const std::string& h) { pin(h); }, [this](const std::string& h) { unpin(h); });
}

std::string SqliteStore::read_blob(const std::string& h) const { return blobs_.read(h); }

void SqliteStore::pin(const std::string& h) {
  std::lock_guard<std::mutex> lock(mu_);
  ++pins_[h];
}

void SqliteStore::unpin(const std::string& h) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = pins_.find(h);
  if (it != pins_.end() && --it->second <= 0) pins_.erase(it);
}

bool SqliteStore::referenced(const std::string& h) const {
  Stmt a(db_, "SELECT 1 FROM jobs WHERE mesh_blob = ?1 OR skeleton_blob = ?1 LIMIT 1");
  a.bind(1, h);
  if (a.step()) return true;
  Stmt b(db_, "SELECT 1 FROM results WHERE blob = ? LIMIT 1");
  b.bind(1, h);
  return b.step();
}

void SqliteStore::collect_locked(const std::string& h) {
  if (!valid_blob_hash(h) || pins_.count(h) || referenced(h)) return;
  blobs_.remove(h);
}

void SqliteStore::collect(const std::string& h) {
  std::lock_guard<std::mutex> lock(mu_);
  collect_locked(h);
}

std::size_t SqliteStore::collect_all() {
  std::lock_guard<std::mutex> lock(mu_);
  // One node owns the data directory: at start every temp file is a dead writer's.
  std::size_t removed = blobs_.clean_tmp(std::chrono::seconds(0));
  for (const auto& h : blobs_.list(&removed)) {
    if (!pins_.count(h) && !referenced(h)) {
      blobs_.remove(h);
      ++removed;
    }
  }
  return removed;
}

void SqliteStore::insert(const Job& j) {
  std::lock_guard<std::mutex> lock(mu_);
  exec("BEGIN IMMEDIATE");
  try {
    Stmt s(db_,
           "INSERT INTO jobs(id, kind, name, format, options, state, stage, progress, created_ms, started_ms, "
           "finished_ms, stage_seconds, error_code, error_message, mesh_blob, mesh_bytes, skeleton_blob, "
           "parent_id, cache_key, cached, attempts, holes_filled, hole_edges_filled) "
           "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    s.bind(1, j.id).bind(2, std::string(api::to_string(j.kind))).bind(3, j.name).bind(4, j.format);
    s.bind(5, api::options_json(j.options).dump()).bind(6, std::string(api::to_string(j.state)));
    s.bind(7, j.stage).bind(8, j.progress).bind(9, j.created_ms).bind(10, j.started_ms);
    s.bind(11, j.finished_ms).bind(12, api::stage_seconds_json(j)).bind(13, j.error_code);
    s.bind(14, j.error_message).bind(15, j.mesh_blob).bind(16, static_cast<std::int64_t>(j.mesh_bytes));
    s.bind(17, j.skeleton_blob).bind(18, j.parent_id).bind(19, j.cache_key);
    s.bind(20, static_cast<std::int64_t>(j.cached ? 1 : 0)).bind(21, static_cast<std::int64_t>(j.attempts));
    s.bind(22, static_cast<std::int64_t>(j.holes_filled)).bind(23, static_cast<std::int64_t>(j.hole_edges_filled));
    s.run();
    for (const auto& [name, blob] : j.results) {
      Stmt r(db_, "INSERT INTO results(job_id, name, blob) VALUES(?,?,?)");
      r.bind(1, j.id).bind(2, name).bind(3, blob);
      r.run();
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::optional<Job> SqliteStore::get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(rmu_);
  Stmt s(rdb_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  Job j = row_to_job(s);
  load_results(rdb_, &j);
  return j;
}

std::optional<Job> SqliteStore::find_cached(const std::string& key) const {
  std::lock_guard<std::mutex> lock(rmu_);
  Stmt s(rdb_, (std::string("SELECT ") + kColumns +
               " FROM jobs WHERE cache_key = ? AND state = 'succeeded' ORDER BY seq DESC LIMIT 5")
                  .c_str());
  s.bind(1, key);
  while (s.step()) {
    Job j = row_to_job(s);
    load_results(rdb_, &j);
    bool complete = true;
    for (const auto& out : j.options.outputs) {
      auto it = j.results.find(out);
      if (it == j.results.end() || !valid_blob_hash(it->second) || !blobs_.exists(it->second)) complete = false;
    }
    if (complete) return j;
  }
  return std::nullopt;
}

api::JobPage SqliteStore::list(int limit, std::optional<std::int64_t> cursor, std::optional<JobState> state) const {
  std::lock_guard<std::mutex> lock(rmu_);
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE seq < ?1";
  if (state) sql += " AND state = ?2";
  sql += " ORDER BY seq DESC LIMIT ?3";
  Stmt s(rdb_, sql.c_str());
  s.bind(1, cursor.value_or(INT64_MAX));
  if (state) s.bind(2, std::string(api::to_string(*state)));
  s.bind(3, static_cast<std::int64_t>(limit) + 1);
  api::JobPage page;
  std::vector<std::int64_t> seqs;
  while (s.step()) {
    page.jobs.push_back(row_to_job(s));
    seqs.push_back(s.i64(21));
  }
  if (static_cast<int>(page.jobs.size()) > limit) {
    page.jobs.pop_back();
    page.next_cursor = seqs[static_cast<std::size_t>(limit) - 1];
  }
  for (auto& j : page.jobs) load_results(rdb_, &j);
  return page;
}

bool SqliteStore::claim(const std::string& id, std::int64_t now_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt s(db_,
         "UPDATE jobs SET state = 'running', started_ms = ?2, attempts = attempts + 1, progress = 0, "
         "stage = 'starting' WHERE id = ?1 AND state = 'queued'");
  s.bind(1, id).bind(2, now_ms);
  s.run();
  return s.changes() == 1;
}

void SqliteStore::set_stage(const std::string& id, const std::string& stage, double progress) {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt s(db_, "UPDATE jobs SET stage = ?2, progress = ?3 WHERE id = ?1 AND state = 'running'");
  s.bind(1, id).bind(2, stage).bind(3, progress);
  s.run();
}

bool SqliteStore::finish(const Job& j) {
  std::lock_guard<std::mutex> lock(mu_);
  exec("BEGIN IMMEDIATE");
  try {
    Stmt s(db_,
           "UPDATE jobs SET state = ?2, stage = ?3, progress = ?4, finished_ms = ?5, stage_seconds = ?6, "
           "error_code = ?7, error_message = ?8, holes_filled = ?9, hole_edges_filled = ?10 "
           "WHERE id = ?1 AND state = 'running'");
    s.bind(1, j.id).bind(2, std::string(api::to_string(j.state))).bind(3, j.stage).bind(4, j.progress);
    s.bind(5, j.finished_ms).bind(6, api::stage_seconds_json(j)).bind(7, j.error_code).bind(8, j.error_message);
    s.bind(9, static_cast<std::int64_t>(j.holes_filled)).bind(10, static_cast<std::int64_t>(j.hole_edges_filled));
    s.run();
    if (s.changes() != 1) {
      exec("ROLLBACK");
      return false;
    }
    for (const auto& [name, blob] : j.results) {
      Stmt r(db_, "INSERT OR REPLACE INTO results(job_id, name, blob) VALUES(?,?,?)");
      r.bind(1, j.id).bind(2, name).bind(3, blob);
      r.run();
    }
    exec("COMMIT");
    return true;
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

bool SqliteStore::requeue(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt s(db_,
         "UPDATE jobs SET state = 'queued', stage = '', progress = 0, started_ms = 0 "
         "WHERE id = ? AND state = 'running'");
  s.bind(1, id);
  s.run();
  return s.changes() == 1;
}

bool SqliteStore::cancel_queued(const std::string& id, std::int64_t now_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt s(db_,
         "UPDATE jobs SET state = 'canceled', finished_ms = ?2, error_code = 'canceled', "
         "error_message = 'canceled by the client' WHERE id = ?1 AND state = 'queued'");
  s.bind(1, id).bind(2, now_ms);
  s.run();
  return s.changes() == 1;
}

std::vector<std::string> SqliteStore::recover() {
  std::lock_guard<std::mutex> lock(mu_);
  exec("UPDATE jobs SET state = 'queued', stage = '', progress = 0, started_ms = 0 WHERE state = 'running'");
  Stmt s(db_, "SELECT id FROM jobs WHERE state = 'queued' ORDER BY seq");
  std::vector<std::string> ids;
  while (s.step()) ids.push_back(s.text(0));
  return ids;
}

bool SqliteStore::remove(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> blobs;
  {
    Stmt s(db_, "SELECT mesh_blob, skeleton_blob FROM jobs WHERE id = ?");
    s.bind(1, id);
    if (!s.step()) return false;
    blobs.push_back(s.text(0));
    if (!s.text(1).empty()) blobs.push_back(s.text(1));
  }
  {
    Stmt s(db_, "SELECT blob FROM results WHERE job_id = ?");
    s.bind(1, id);
    while (s.step()) blobs.push_back(s.text(0));
  }
  {
    Stmt s(db_, "DELETE FROM jobs WHERE id = ?");
    s.bind(1, id);
    s.run();
  }
  for (const auto& b : blobs) collect_locked(b);
  return true;
}

std::map<std::string, std::int64_t> SqliteStore::count_by_state() const {
  std::lock_guard<std::mutex> lock(rmu_);
  std::map<std::string, std::int64_t> out;
  for (auto st : {JobState::queued, JobState::running, JobState::succeeded, JobState::failed, JobState::canceled})
    out[api::to_string(st)] = 0;
  Stmt s(rdb_, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  while (s.step()) out[s.text(0)] = s.i64(1);
  return out;
}

}  // namespace meshrig::server
