#include "server/pg_store.h"

#include <libpq-fe.h>
#include <poll.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <chrono>
#include <cstdio>
#include <memory>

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

void quiet_notices(void*, const char*) {}  // "relation already exists, skipping" etc. must not reach stderr

// Versioned migrations: kMigrations[i] takes the schema from version i to i + 1. Never edit one
// that has shipped; append. Applied in one transaction under an advisory lock.
const char* kMigrations[] = {R"sql(
CREATE TABLE jobs(
  seq BIGSERIAL PRIMARY KEY,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  name TEXT NOT NULL,
  format TEXT NOT NULL,
  options TEXT NOT NULL,
  state TEXT NOT NULL,
  stage TEXT NOT NULL DEFAULT '',
  progress DOUBLE PRECISION NOT NULL DEFAULT 0,
  created_ms BIGINT NOT NULL,
  started_ms BIGINT NOT NULL DEFAULT 0,
  finished_ms BIGINT NOT NULL DEFAULT 0,
  stage_seconds TEXT NOT NULL DEFAULT '[]',
  error_code TEXT NOT NULL DEFAULT '',
  error_message TEXT NOT NULL DEFAULT '',
  mesh_blob TEXT NOT NULL,
  mesh_bytes BIGINT NOT NULL,
  skeleton_blob TEXT NOT NULL DEFAULT '',
  parent_id TEXT NOT NULL DEFAULT '',
  cache_key TEXT NOT NULL,
  cached INTEGER NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0,
  node TEXT NOT NULL DEFAULT '',
  lease_until TIMESTAMPTZ,
  cancel_requested BOOLEAN NOT NULL DEFAULT FALSE);
CREATE INDEX jobs_state ON jobs(state, seq);
CREATE INDEX jobs_cache ON jobs(cache_key);
CREATE INDEX jobs_mesh ON jobs(mesh_blob);
CREATE INDEX jobs_skeleton ON jobs(skeleton_blob);
CREATE TABLE results(
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  blob TEXT NOT NULL,
  PRIMARY KEY(job_id, name));
CREATE INDEX results_blob ON results(blob);
CREATE TABLE blobs(
  sha256 TEXT PRIMARY KEY,
  data BYTEA NOT NULL,
  size BIGINT NOT NULL,
  pinned_until TIMESTAMPTZ NOT NULL);
CREATE FUNCTION meshrig_jobs_changed() RETURNS trigger LANGUAGE plpgsql AS
  $$ BEGIN PERFORM pg_notify('meshrig_jobs', ''); RETURN NULL; END $$;
CREATE TRIGGER jobs_changed AFTER INSERT OR DELETE OR UPDATE OF state, stage ON jobs
  FOR EACH STATEMENT EXECUTE FUNCTION meshrig_jobs_changed();
)sql",
                             // 2: blobs as files in a shared --blob-dir (pins per node) and settings
                             // every node must agree on (where the blobs are).
                             R"sql(
CREATE TABLE blob_pins(
  sha256 TEXT NOT NULL,
  node TEXT NOT NULL,
  pinned_until TIMESTAMPTZ NOT NULL,
  PRIMARY KEY(sha256, node));
CREATE TABLE settings(
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL);
)sql",
                             // 3: what hole filling closed (-1: it did not run).
                             R"sql(
ALTER TABLE jobs ADD COLUMN holes_filled INTEGER NOT NULL DEFAULT -1;
ALTER TABLE jobs ADD COLUMN hole_edges_filled INTEGER NOT NULL DEFAULT 0;
)sql"};

constexpr const char* kColumns =
    "id, kind, name, format, options, state, stage, progress, created_ms, started_ms, finished_ms, "
    "stage_seconds, error_code, error_message, mesh_blob, mesh_bytes, skeleton_blob, parent_id, "
    "cache_key, cached, attempts, seq, holes_filled, hole_edges_filled";

// How long a written or reused blob is safe from collection while its job record is being
// written (on any node). Unreferenced blobs go at the next collection after that.
constexpr const char* kPinWindow = "interval '10 minutes'";

using Result = std::unique_ptr<PGresult, decltype(&PQclear)>;

struct Param {
  std::string value;
  bool binary = false;
  Param(std::string v) : value(std::move(v)) {}
  Param(const char* v) : value(v) {}
  Param(std::int64_t v) : value(std::to_string(v)) {}
  Param(int v) : value(std::to_string(v)) {}
  Param(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    value = buf;
  }
  static Param bytes(std::string_view b) {
    Param p{std::string(b)};
    p.binary = true;
    return p;
  }
};

Result run_on(PGconn* c, const char* sql, const std::vector<Param>& ps = {}, bool binary_result = false) {
  std::vector<const char*> vals;
  std::vector<int> lens, fmts;
  for (const auto& p : ps) {
    vals.push_back(p.value.data());
    lens.push_back(static_cast<int>(p.value.size()));
    fmts.push_back(p.binary ? 1 : 0);
  }
  Result r(PQexecParams(c, sql, static_cast<int>(ps.size()), nullptr, vals.data(), lens.data(), fmts.data(),
                        binary_result ? 1 : 0),
           &PQclear);
  auto st = r ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) {
    std::string msg = r ? PQresultErrorMessage(r.get()) : PQerrorMessage(c);
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    io_fail("postgresql: " + msg);
  }
  return r;
}

std::string text(const PGresult* r, int row, int col) {
  return std::string(PQgetvalue(r, row, col), static_cast<std::size_t>(PQgetlength(r, row, col)));
}
std::int64_t i64(const PGresult* r, int row, int col) { return std::stoll(text(r, row, col)); }
int changes(const PGresult* r) {
  const char* n = PQcmdTuples(const_cast<PGresult*>(r));
  return n && *n ? std::atoi(n) : 0;
}

Job row_to_job(const PGresult* r, int i) {
  Job j;
  j.id = text(r, i, 0);
  j.kind = text(r, i, 1) == "reskin" ? api::JobKind::reskin : api::JobKind::rig;
  j.name = text(r, i, 2);
  j.format = text(r, i, 3);
  try {
    j.options = api::parse_options(text(r, i, 4));
  } catch (const Error&) {
  }
  api::parse_job_state(text(r, i, 5), &j.state);
  j.stage = text(r, i, 6);
  j.progress = std::stod(text(r, i, 7));
  j.created_ms = i64(r, i, 8);
  j.started_ms = i64(r, i, 9);
  j.finished_ms = i64(r, i, 10);
  api::parse_stage_seconds(text(r, i, 11), &j);
  j.error_code = text(r, i, 12);
  j.error_message = text(r, i, 13);
  j.mesh_blob = text(r, i, 14);
  j.mesh_bytes = i64(r, i, 15);
  j.skeleton_blob = text(r, i, 16);
  j.parent_id = text(r, i, 17);
  j.cache_key = text(r, i, 18);
  j.cached = i64(r, i, 19) != 0;
  j.attempts = static_cast<int>(i64(r, i, 20));
  j.holes_filled = static_cast<int>(i64(r, i, 22));
  j.hole_edges_filled = static_cast<int>(i64(r, i, 23));
  return j;
}

void load_results(PGconn* c, Job* j) {
  Result r = run_on(c, "SELECT name, blob FROM results WHERE job_id = $1", {j->id});
  for (int i = 0; i < PQntuples(r.get()); ++i) j->results[text(r.get(), i, 0)] = text(r.get(), i, 1);
}

std::string lease_sql() { return "now() + $LEASE::bigint * interval '1 millisecond'"; }

// Replaces $LEASE in `sql` by the parameter number `n`.
std::string with_lease(std::string sql, int n) {
  auto p = sql.find("$LEASE");
  if (p != std::string::npos) sql.replace(p, 6, "$" + std::to_string(n));
  return sql;
}

std::string text_array(const std::vector<std::string>& v) {
  std::string arr = "{";
  for (std::size_t i = 0; i < v.size(); ++i) arr += (i ? "," : "") + v[i];
  return arr + "}";
}

std::string default_node() {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  return std::string(host) + ":" + std::to_string(::getpid()) + ":" + random_id().substr(0, 8);
}

}  // namespace

// A pooled connection, returned on scope exit (closed if it broke).
class PgStore::Conn {
 public:
  explicit Conn(const PgStore& s) : s_(s), c_(s.acquire()) {}
  ~Conn() { s_.release(c_); }
  PGconn* get() const { return c_; }

 private:
  const PgStore& s_;
  PGconn* c_;
};

namespace {

// BEGIN on construction; ROLLBACK unless commit() ran.
class Tx {
 public:
  explicit Tx(PGconn* c) : c_(c) { run_on(c_, "BEGIN"); }
  ~Tx() {
    if (!done_) PQclear(PQexec(c_, "ROLLBACK"));
  }
  void commit() {
    run_on(c_, "COMMIT");
    done_ = true;
  }

 private:
  PGconn* c_;
  bool done_ = false;
};

// Bytes are kept in memory and written in one INSERT on commit.
class PgBlobWriter : public api::BlobWriter {
 public:
  explicit PgBlobWriter(std::function<void(const std::string&, std::string_view)> put) : put_(std::move(put)) {}
  bool write(const char* data, std::size_t n) override {
    try {
      buf_.append(data, n);
    } catch (const std::bad_alloc&) {
      return false;
    }
    hash_.update(data, n);
    return true;
  }
  std::uint64_t size() const override { return buf_.size(); }
  std::string commit() override {
    std::string h = hash_.hex();
    put_(h, buf_);
    std::string().swap(buf_);
    return h;
  }

 private:
  std::function<void(const std::string&, std::string_view)> put_;
  std::string buf_;
  Sha256 hash_;
};

}  // namespace

PgStore::PgStore(const std::string& conninfo, StoreOptions options)
    : conninfo_(conninfo), options_(std::move(options)) {
  if (options_.node.empty()) options_.node = default_node();
  if (options_.lease_ms < 100) throw Error(ErrorCode::invalid_options, "--lease-ms must be at least 100");
  if (!options_.blob_dir.empty()) files_ = std::make_unique<BlobDir>(options_.blob_dir);
  try {
    migrate();
    check_blob_location();
  } catch (...) {  // the destructor will not run: close the pooled connections here
    for (PGconn* c : idle_) PQfinish(c);
    idle_.clear();
    throw;
  }
  listener_ = std::thread([this] { listen_loop(); });
}

PgStore::~PgStore() {
  stop_ = true;
  if (listener_.joinable()) listener_.join();
  std::lock_guard<std::mutex> lock(pool_mu_);
  for (PGconn* c : idle_) PQfinish(c);
  idle_.clear();
}

PGconn* PgStore::acquire() const {
  std::unique_lock<std::mutex> lock(pool_mu_);
  pool_cv_.wait(lock, [&] { return !idle_.empty() || open_ < kMaxConnections; });
  if (!idle_.empty()) {
    PGconn* c = idle_.back();
    idle_.pop_back();
    return c;
  }
  ++open_;
  lock.unlock();
  PGconn* c = PQconnectdb(conninfo_.c_str());
  if (!c || PQstatus(c) != CONNECTION_OK) {
    std::string msg = c ? PQerrorMessage(c) : "out of memory";
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    if (c) PQfinish(c);
    {
      std::lock_guard<std::mutex> l(pool_mu_);
      --open_;
    }
    pool_cv_.notify_one();
    io_fail("cannot connect to PostgreSQL: " + msg);
  }
  PQsetNoticeProcessor(c, quiet_notices, nullptr);
  return c;
}

void PgStore::release(PGconn* c) const {
  {
    std::lock_guard<std::mutex> lock(pool_mu_);
    if (PQstatus(c) == CONNECTION_OK && PQtransactionStatus(c) == PQTRANS_IDLE) {
      idle_.push_back(c);
    } else {
      PQfinish(c);
      --open_;
    }
  }
  pool_cv_.notify_one();
}

void PgStore::migrate() {
  Conn c(*this);
  Tx tx(c.get());
  run_on(c.get(), "SELECT pg_advisory_xact_lock(7265746967)");  // one node migrates at a time
  run_on(c.get(),
         "CREATE TABLE IF NOT EXISTS schema_version(version INTEGER NOT NULL, "
         "applied_at TIMESTAMPTZ NOT NULL DEFAULT now())");
  Result v = run_on(c.get(), "SELECT COALESCE(MAX(version), 0) FROM schema_version");
  int current = static_cast<int>(i64(v.get(), 0, 0));
  constexpr int latest = static_cast<int>(sizeof kMigrations / sizeof kMigrations[0]);
  if (current > latest)
    io_fail("the database's schema version " + std::to_string(current) + " is newer than this meshrig's (" +
            std::to_string(latest) + ")");
  for (int i = current; i < latest; ++i) {
    Result r(PQexec(c.get(), kMigrations[i]), &PQclear);
    if (PQresultStatus(r.get()) != PGRES_COMMAND_OK)
      io_fail("postgresql migration " + std::to_string(i + 1) + ": " + PQresultErrorMessage(r.get()));
    run_on(c.get(), "INSERT INTO schema_version(version) VALUES($1)", {i + 1});
  }
  tx.commit();
  schema_version_ = std::max(current, latest);
}

void PgStore::on_change(std::function<void()> fn) {
  std::lock_guard<std::mutex> lock(listen_mu_);  // held while it runs: after this, the old one is not running
  listener_fn_ = std::move(fn);
}

void PgStore::listen_loop() {
  PGconn* c = nullptr;
  while (!stop_) {
    if (!c) {
      c = PQconnectdb(conninfo_.c_str());
      if (PQstatus(c) == CONNECTION_OK) {
        PQsetNoticeProcessor(c, quiet_notices, nullptr);
        PQclear(PQexec(c, "LISTEN meshrig_jobs"));
      } else {
        PQfinish(c);
        c = nullptr;
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        continue;
      }
    }
    pollfd p{PQsocket(c), POLLIN, 0};
    int n = ::poll(&p, 1, 200);
    if (n <= 0) continue;
    if (!PQconsumeInput(c)) {  // the server went away: reconnect
      PQfinish(c);
      c = nullptr;
      continue;
    }
    bool any = false;
    while (PGnotify* note = PQnotifies(c)) {
      any = true;
      PQfreemem(note);
    }
    if (any) {
      std::lock_guard<std::mutex> lock(listen_mu_);
      if (listener_fn_) listener_fn_();
    }
  }
  if (c) PQfinish(c);
}

// --- blobs
//
// Blobs in a shared directory (--blob-dir). The bytes are files in a BlobDir that every node
// mounts; the references (jobs, results) and the pins are rows in PostgreSQL. A node may
// delete a blob file only when no job references it and no node pins it, and another node
// may be writing that very blob (the same bytes uploaded twice) at the same moment. So:
//  - Each blob has an advisory lock (kBlobLockSpace, the hash's first 32 bits), taken in a
//    transaction by a writer's pin and by a collection.
//  - A writer commits its pin row (blob_pins: hash, node, pinned_until = now + 10 min)
//    before it renames the temp file into place (BlobDir's pin hook), and deletes the row
//    only after the job row referencing the blob is committed (unpin).
//  - A collection takes the lock, checks in the same transaction that no job or result
//    references the blob and no pin row is live, unlinks the file, then commits.
//  Either the writer's pin commits first (the collection then sees it and keeps the file),
//  or the collection holds the lock first (the writer's pin waits, and its rename comes after
//  the unlink). A pin whose node died expires after 10 minutes; in-memory pins alone would
//  not do, since other nodes cannot see them. Temp files of a writer on another node are
//  kept: each writer holds an flock on its temp file, and only files untouched for
//  kTmpGrace are looked at (BlobDir::clean_tmp).

namespace {

constexpr int kBlobLockSpace = 0x626c6f62;  // "blob": pg_advisory_xact_lock(space, key)
constexpr std::chrono::minutes kTmpGrace{15};

void lock_blob(PGconn* c, const std::string& h) {
  auto key = static_cast<std::int32_t>(static_cast<std::uint32_t>(std::stoul(h.substr(0, 8), nullptr, 16)));
  run_on(c, "SELECT pg_advisory_xact_lock($1::int, $2::int)", {kBlobLockSpace, static_cast<int>(key)});
}

// The SQL condition "blob $1 is referenced or pinned by any node".
constexpr const char* kBlobInUse =
    "(EXISTS (SELECT 1 FROM jobs WHERE mesh_blob = $1 OR skeleton_blob = $1) "
    "OR EXISTS (SELECT 1 FROM results WHERE blob = $1) "
    "OR EXISTS (SELECT 1 FROM blob_pins WHERE sha256 = $1 AND pinned_until >= now()))";

}  // namespace

void PgStore::check_blob_location() {
  // Every node of a database must keep its blobs in the same place: the first node to open the
  // database records it; a node started otherwise is refused. With --blob-dir, a marker file
  // holding a random id recorded in the database proves that the directory is the shared one
  // (not, say, an empty local directory where the shared mount was meant to be).
  const std::string where = files_ ? "directory" : "postgresql";
  Conn c(*this);
  Tx tx(c.get());
  run_on(c.get(), "SELECT pg_advisory_xact_lock(7265746967)");
  Result r = run_on(c.get(), "SELECT value FROM settings WHERE key = 'blobs'");
  if (PQntuples(r.get()) == 0) {
    Result any = run_on(c.get(), "SELECT EXISTS (SELECT 1 FROM blobs)");
    if (files_ && text(any.get(), 0, 0) == "t")
      throw Error(ErrorCode::invalid_options,
                  "--blob-dir: this database already holds blobs in PostgreSQL; start without --blob-dir");
    run_on(c.get(), "INSERT INTO settings(key, value) VALUES('blobs', $1)", {where});
  } else if (text(r.get(), 0, 0) != where) {
    throw Error(ErrorCode::invalid_options,
                files_ ? "--blob-dir: this database keeps its blobs in PostgreSQL; start without --blob-dir"
                       : "this database keeps its blobs in a shared directory: start with --blob-dir DIR "
                         "(the directory the other nodes use)");
  }
  if (files_) {
    const fs::path marker = files_->root() / "meshrig-store-id";
    Result id = run_on(c.get(), "SELECT value FROM settings WHERE key = 'blob_dir_id'");
    std::string on_disk;
    {
      std::ifstream in(marker);
      std::getline(in, on_disk);
    }
    if (PQntuples(id.get()) == 1) {
      if (on_disk != text(id.get(), 0, 0))
        throw Error(ErrorCode::invalid_options,
                    "--blob-dir " + files_->root().string() +
                        " is not the directory this database's other nodes use (its meshrig-store-id " +
                        (on_disk.empty() ? "is missing" : "differs") + "): mount the shared directory there");
    } else {
      std::string fresh = random_id();
      {
        std::ofstream out(marker, std::ios::trunc);
        out << fresh << "\n";
        out.flush();
        if (!out) io_fail("cannot write " + marker.string());
      }
      int fd = ::open(marker.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
      }
      run_on(c.get(), "INSERT INTO settings(key, value) VALUES('blob_dir_id', $1)", {fresh});
    }
  }
  tx.commit();
}

std::unique_ptr<api::BlobWriter> PgStore::new_blob() {
  if (files_) return files_->writer([this](const std::string& h) { pin(h); }, [this](const std::string& h) { unpin(h); });
  return std::make_unique<PgBlobWriter>([this](const std::string& h, std::string_view b) { put_blob(h, b); });
}

void PgStore::put_blob(const std::string& h, std::string_view bytes) {
  pin_local(h);  // local pin first: the row's pinned_until covers other nodes
  try {
    Conn c(*this);
    Result u = run_on(c.get(),
                      (std::string("UPDATE blobs SET pinned_until = GREATEST(pinned_until, now() + ") + kPinWindow +
                       ") WHERE sha256 = $1")
                          .c_str(),
                      {h});
    if (changes(u.get()) == 1) return;  // stored already: do not send the bytes again
    run_on(c.get(),
           (std::string("INSERT INTO blobs(sha256, data, size, pinned_until) VALUES($1, $2, $3, now() + ") +
            kPinWindow + ") ON CONFLICT (sha256) DO UPDATE SET pinned_until = EXCLUDED.pinned_until")
               .c_str(),
           {h, Param::bytes(bytes), static_cast<std::int64_t>(bytes.size())});
  } catch (...) {
    unpin_local(h);
    throw;
  }
}

std::string PgStore::write_blob(std::string_view bytes) {
  if (files_)
    return files_->write(
        bytes, [this](const std::string& h) { pin(h); }, [this](const std::string& h) { unpin(h); });
  std::string h = sha256_hex(bytes);
  put_blob(h, bytes);
  return h;
}

std::string PgStore::read_blob(const std::string& h) const {
  if (!valid_blob_hash(h)) throw Error(ErrorCode::internal, "not a blob hash");
  if (files_) return files_->read(h);
  Conn c(*this);
  Result r = run_on(c.get(), "SELECT data FROM blobs WHERE sha256 = $1", {h}, /*binary_result=*/true);
  if (PQntuples(r.get()) != 1) io_fail("blob " + h + " is missing");
  std::string data(PQgetvalue(r.get(), 0, 0), static_cast<std::size_t>(PQgetlength(r.get(), 0, 0)));
  if (sha256_hex(data) != h) io_fail("blob " + h + " is corrupt (hash mismatch)");
  return data;
}

void PgStore::pin_local(const std::string& h) {
  std::lock_guard<std::mutex> lock(pins_mu_);
  ++pins_[h];
}

bool PgStore::unpin_local(const std::string& h) {
  std::lock_guard<std::mutex> lock(pins_mu_);
  auto it = pins_.find(h);
  if (it == pins_.end()) return false;
  if (--it->second > 0) return false;
  pins_.erase(it);
  return true;
}

bool PgStore::pinned_locally(const std::string& h) {
  std::lock_guard<std::mutex> lock(pins_mu_);
  return pins_.count(h) != 0;
}

void PgStore::db_pin(PGconn* c, std::vector<std::string> hs, const std::string& owner) const {
  std::sort(hs.begin(), hs.end());  // one lock order everywhere
  hs.erase(std::unique(hs.begin(), hs.end()), hs.end());
  Tx tx(c);
  for (const auto& h : hs) {
    lock_blob(c, h);
    run_on(c,
           (std::string("INSERT INTO blob_pins(sha256, node, pinned_until) VALUES($1, $2, now() + ") + kPinWindow +
            ") ON CONFLICT (sha256, node) DO UPDATE SET pinned_until = EXCLUDED.pinned_until")
               .c_str(),
           {h, owner});
  }
  tx.commit();
}

void PgStore::pin(const std::string& h) {
  if (!files_) {
    pin_local(h);
    return;
  }
  std::lock_guard<std::mutex> lock(db_pins_mu_);
  pin_local(h);
  try {
    Conn c(*this);
    db_pin(c.get(), {h}, options_.node);
  } catch (...) {
    unpin_local(h);
    throw;
  }
}

void PgStore::unpin(const std::string& h) {
  if (!files_) {
    unpin_local(h);
    return;
  }
  std::lock_guard<std::mutex> lock(db_pins_mu_);
  if (!unpin_local(h)) return;
  try {
    Conn c(*this);
    run_on(c.get(), "DELETE FROM blob_pins WHERE sha256 = $1 AND node = $2", {h, options_.node});
  } catch (const Error&) {
    // The row expires on its own; the blob is merely kept a little longer.
  }
}

bool PgStore::collect_file(const std::string& h) {
  Conn c(*this);
  Tx tx(c.get());
  lock_blob(c.get(), h);
  Result r = run_on(c.get(), (std::string("SELECT ") + kBlobInUse).c_str(), {h});
  if (text(r.get(), 0, 0) == "t") return false;
  bool had = files_->exists(h);
  files_->remove(h);  // under the lock: no writer of this blob can pin (and so rename) now
  run_on(c.get(), "DELETE FROM blob_pins WHERE sha256 = $1", {h});  // only expired ones are left
  tx.commit();
  return had;
}

void PgStore::collect(const std::string& h) {
  if (!valid_blob_hash(h) || pinned_locally(h)) return;
  if (files_) {
    collect_file(h);
    return;
  }
  Conn c(*this);
  run_on(c.get(),
         "DELETE FROM blobs WHERE sha256 = $1 AND pinned_until < now() "
         "AND NOT EXISTS (SELECT 1 FROM jobs WHERE mesh_blob = $1 OR skeleton_blob = $1) "
         "AND NOT EXISTS (SELECT 1 FROM results WHERE blob = $1)",
         {h});
}

std::size_t PgStore::collect_all() {
  std::vector<std::string> pinned;
  {
    std::lock_guard<std::mutex> lock(pins_mu_);
    for (const auto& [h, n] : pins_) pinned.push_back(h);
  }
  if (files_) {
    std::size_t removed = files_->clean_tmp(kTmpGrace);
    std::vector<std::string> all = files_->list(&removed);
    // Cheap filter first, without locks; each candidate is then checked again under its lock.
    constexpr std::size_t kBatch = 1000;
    for (std::size_t i = 0; i < all.size(); i += kBatch) {
      std::vector<std::string> batch(all.begin() + static_cast<std::ptrdiff_t>(i),
                                     all.begin() + static_cast<std::ptrdiff_t>(std::min(all.size(), i + kBatch)));
      std::vector<std::string> unused;
      {
        Conn c(*this);
        Result r = run_on(c.get(),
                          "SELECT h FROM unnest($1::text[]) AS h WHERE NOT EXISTS (SELECT 1 FROM jobs WHERE "
                          "mesh_blob = h OR skeleton_blob = h) AND NOT EXISTS (SELECT 1 FROM results WHERE blob = h) "
                          "AND NOT EXISTS (SELECT 1 FROM blob_pins WHERE sha256 = h AND pinned_until >= now())",
                          {text_array(batch)});
        for (int k = 0; k < PQntuples(r.get()); ++k) unused.push_back(text(r.get(), k, 0));
      }
      for (const auto& h : unused)
        if (!pinned_locally(h) && collect_file(h)) ++removed;
    }
    Conn c(*this);
    run_on(c.get(), "DELETE FROM blob_pins WHERE pinned_until < now()");  // pins of nodes that died
    return removed;
  }
  Conn c(*this);
  Result r = run_on(c.get(),
                    "DELETE FROM blobs b WHERE b.pinned_until < now() AND NOT (b.sha256 = ANY($1::text[])) "
                    "AND NOT EXISTS (SELECT 1 FROM jobs WHERE mesh_blob = b.sha256 OR skeleton_blob = b.sha256) "
                    "AND NOT EXISTS (SELECT 1 FROM results WHERE blob = b.sha256)",
                    {text_array(pinned)});
  return static_cast<std::size_t>(changes(r.get()));
}

// --- jobs

void PgStore::insert(const Job& j) {
  Conn c(*this);
  Tx tx(c.get());
  run_on(c.get(),
         "INSERT INTO jobs(id, kind, name, format, options, state, stage, progress, created_ms, started_ms, "
         "finished_ms, stage_seconds, error_code, error_message, mesh_blob, mesh_bytes, skeleton_blob, "
         "parent_id, cache_key, cached, attempts, holes_filled, hole_edges_filled) "
         "VALUES($1,$2,$3,$4,$5,$6,$7,$8,$9,$10,$11,$12,$13,$14,$15,$16,$17,$18,$19,$20,$21,$22,$23)",
         {j.id, api::to_string(j.kind), j.name, j.format, api::options_json(j.options).dump(),
          api::to_string(j.state), j.stage, j.progress, j.created_ms, j.started_ms, j.finished_ms,
          api::stage_seconds_json(j), j.error_code, j.error_message, j.mesh_blob, j.mesh_bytes, j.skeleton_blob,
          j.parent_id, j.cache_key, j.cached ? 1 : 0, j.attempts, j.holes_filled, j.hole_edges_filled});
  for (const auto& [name, blob] : j.results)
    run_on(c.get(), "INSERT INTO results(job_id, name, blob) VALUES($1, $2, $3)", {j.id, name, blob});
  tx.commit();
}

std::optional<Job> PgStore::get(const std::string& id) const {
  Conn c(*this);
  Result r = run_on(c.get(), (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = $1").c_str(), {id});
  if (PQntuples(r.get()) != 1) return std::nullopt;
  Job j = row_to_job(r.get(), 0);
  load_results(c.get(), &j);
  return j;
}

std::optional<Job> PgStore::find_cached(const std::string& key) const {
  Conn c(*this);
  Result r = run_on(c.get(),
                    (std::string("SELECT ") + kColumns +
                     " FROM jobs WHERE cache_key = $1 AND state = 'succeeded' ORDER BY seq DESC LIMIT 5")
                        .c_str(),
                    {key});
  for (int i = 0; i < PQntuples(r.get()); ++i) {
    Job j = row_to_job(r.get(), i);
    load_results(c.get(), &j);
    std::vector<std::string> need;
    bool complete = true;
    for (const auto& out : j.options.outputs) {
      auto it = j.results.find(out);
      if (it == j.results.end() || !valid_blob_hash(it->second)) complete = false;
      else need.push_back(it->second);
    }
    if (!complete) continue;
    std::sort(need.begin(), need.end());
    need.erase(std::unique(need.begin(), need.end()), need.end());
    if (files_) {
      // Pinned for a while (the new job's record will reference them), then checked present:
      // a collection either kept them for the pin or removed them before it.
      db_pin(c.get(), need, options_.node + ":cache");
      if (std::all_of(need.begin(), need.end(), [&](const std::string& h) { return files_->exists(h); })) return j;
      continue;
    }
    // Present and pinned for a while: the new job's record will reference them.
    Result p = run_on(c.get(),
                      (std::string("UPDATE blobs SET pinned_until = GREATEST(pinned_until, now() + ") + kPinWindow +
                       ") WHERE sha256 = ANY($1::text[])")
                          .c_str(),
                      {text_array(need)});
    if (changes(p.get()) == static_cast<int>(need.size())) return j;
  }
  return std::nullopt;
}

api::JobPage PgStore::list(int limit, std::optional<std::int64_t> cursor, std::optional<JobState> state) const {
  Conn c(*this);
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE seq < $1";
  std::vector<Param> ps{cursor.value_or(INT64_MAX), static_cast<std::int64_t>(limit) + 1};
  if (state) {
    sql += " AND state = $3";
    ps.emplace_back(api::to_string(*state));
  }
  sql += " ORDER BY seq DESC LIMIT $2";
  Result r = run_on(c.get(), sql.c_str(), ps);
  api::JobPage page;
  std::vector<std::int64_t> seqs;
  for (int i = 0; i < PQntuples(r.get()); ++i) {
    page.jobs.push_back(row_to_job(r.get(), i));
    seqs.push_back(i64(r.get(), i, 21));
  }
  if (static_cast<int>(page.jobs.size()) > limit) {
    page.jobs.pop_back();
    page.next_cursor = seqs[static_cast<std::size_t>(limit) - 1];
  }
  for (auto& j : page.jobs) load_results(c.get(), &j);
  return page;
}

bool PgStore::claim(const std::string& id, std::int64_t now_ms) {
  Conn c(*this);
  Result r = run_on(c.get(),
                    with_lease("UPDATE jobs SET state = 'running', node = $3, lease_until = " + lease_sql() +
                                   ", attempts = attempts + 1, progress = 0, stage = 'starting', started_ms = $2, "
                                   "cancel_requested = FALSE WHERE id = $1 AND state = 'queued'",
                               4)
                        .c_str(),
                    {id, now_ms, options_.node, static_cast<std::int64_t>(options_.lease_ms)});
  return changes(r.get()) == 1;
}

std::optional<std::string> PgStore::claim_next(std::int64_t now_ms) {
  Conn c(*this);
  // Oldest first; rows another node is claiming right now are skipped, not waited for.
  Result r = run_on(
      c.get(),
      with_lease("UPDATE jobs SET state = 'running', node = $2, lease_until = " + lease_sql() +
                     ", attempts = attempts + 1, progress = 0, stage = 'starting', started_ms = $1, "
                     "cancel_requested = FALSE WHERE seq = (SELECT seq FROM jobs WHERE state = 'queued' "
                     "OR (state = 'running' AND lease_until < now()) ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED) "
                     "RETURNING id",
                 3)
          .c_str(),
      {now_ms, options_.node, static_cast<std::int64_t>(options_.lease_ms)});
  if (PQntuples(r.get()) != 1) return std::nullopt;
  return text(r.get(), 0, 0);
}

bool PgStore::renew(const std::string& id, bool* cancel) {
  Conn c(*this);
  Result r = run_on(c.get(),
                    with_lease("UPDATE jobs SET lease_until = " + lease_sql() +
                                   " WHERE id = $1 AND state = 'running' AND node = $2 RETURNING cancel_requested",
                               3)
                        .c_str(),
                    {id, options_.node, static_cast<std::int64_t>(options_.lease_ms)});
  if (PQntuples(r.get()) != 1) return false;
  *cancel = text(r.get(), 0, 0) == "t";
  return true;
}

void PgStore::request_cancel(const std::string& id) {
  Conn c(*this);
  run_on(c.get(), "UPDATE jobs SET cancel_requested = TRUE WHERE id = $1 AND state = 'running'", {id});
}

void PgStore::set_stage(const std::string& id, const std::string& stage, double progress) {
  Conn c(*this);
  run_on(c.get(), "UPDATE jobs SET stage = $2, progress = $3 WHERE id = $1 AND state = 'running' AND node = $4",
         {id, stage, progress, options_.node});
}

bool PgStore::finish(const Job& j) {
  Conn c(*this);
  Tx tx(c.get());
  // Only the node holding the job records its outcome: a node that lost its lease (the job
  // was claimed again elsewhere) stores nothing.
  Result r = run_on(c.get(),
                    "UPDATE jobs SET state = $2, stage = $3, progress = $4, finished_ms = $5, stage_seconds = $6, "
                    "error_code = $7, error_message = $8, lease_until = NULL, holes_filled = $10, "
                    "hole_edges_filled = $11 "
                    "WHERE id = $1 AND state = 'running' AND node = $9",
                    {j.id, api::to_string(j.state), j.stage, j.progress, j.finished_ms, api::stage_seconds_json(j),
                     j.error_code, j.error_message, options_.node, j.holes_filled, j.hole_edges_filled});
  if (changes(r.get()) != 1) return false;
  for (const auto& [name, blob] : j.results)
    run_on(c.get(),
           "INSERT INTO results(job_id, name, blob) VALUES($1, $2, $3) "
           "ON CONFLICT (job_id, name) DO UPDATE SET blob = EXCLUDED.blob",
           {j.id, name, blob});
  tx.commit();
  return true;
}

bool PgStore::requeue(const std::string& id) {
  Conn c(*this);
  Result r = run_on(c.get(),
                    "UPDATE jobs SET state = 'queued', stage = '', progress = 0, started_ms = 0, node = '', "
                    "lease_until = NULL WHERE id = $1 AND state = 'running' AND node = $2",
                    {id, options_.node});
  return changes(r.get()) == 1;
}

bool PgStore::cancel_queued(const std::string& id, std::int64_t now_ms) {
  Conn c(*this);
  Result r = run_on(c.get(),
                    "UPDATE jobs SET state = 'canceled', finished_ms = $2, error_code = 'canceled', "
                    "error_message = 'canceled by the client' WHERE id = $1 AND state = 'queued'",
                    {id, now_ms});
  return changes(r.get()) == 1;
}

std::vector<std::string> PgStore::recover() {
  // Other nodes' running jobs are theirs until their leases run out; claim_next() takes
  // those over. Nothing to reset here: report the queue.
  Conn c(*this);
  Result r = run_on(c.get(), "SELECT id FROM jobs WHERE state = 'queued' ORDER BY seq");
  std::vector<std::string> ids;
  for (int i = 0; i < PQntuples(r.get()); ++i) ids.push_back(text(r.get(), i, 0));
  return ids;
}

bool PgStore::remove(const std::string& id) {
  std::vector<std::string> blobs;
  {
    Conn c(*this);
    Tx tx(c.get());
    Result res = run_on(c.get(), "SELECT blob FROM results WHERE job_id = $1", {id});
    Result j = run_on(c.get(), "DELETE FROM jobs WHERE id = $1 RETURNING mesh_blob, skeleton_blob", {id});
    if (PQntuples(j.get()) != 1) return false;  // rolled back
    blobs.push_back(text(j.get(), 0, 0));
    if (!text(j.get(), 0, 1).empty()) blobs.push_back(text(j.get(), 0, 1));
    for (int i = 0; i < PQntuples(res.get()); ++i) blobs.push_back(text(res.get(), i, 0));
    tx.commit();  // the results rows go with ON DELETE CASCADE
  }
  for (const auto& b : blobs) collect(b);
  return true;
}

std::map<std::string, std::int64_t> PgStore::count_by_state() const {
  std::map<std::string, std::int64_t> out;
  for (auto st : {JobState::queued, JobState::running, JobState::succeeded, JobState::failed, JobState::canceled})
    out[api::to_string(st)] = 0;
  Conn c(*this);
  Result r = run_on(c.get(), "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  for (int i = 0; i < PQntuples(r.get()); ++i) out[text(r.get(), i, 0)] = i64(r.get(), i, 1);
  return out;
}

std::unique_ptr<Store> open_pg_store(const std::string& conninfo, const StoreOptions& options) {
  return std::make_unique<PgStore>(conninfo, options);
}

}  // namespace meshrig::server
