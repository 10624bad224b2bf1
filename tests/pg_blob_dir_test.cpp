// PostgreSQL with --blob-dir: blob bytes as files in one directory shared by every node, job
// rows and references in a real PostgreSQL cluster. First two stores ("nodes") opened in this
// process on one database and one directory (pins, collection races, temp files, corruption),
// then meshrig processes: two API nodes and workers, kill -9 mid-job, deletes, a full disk.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "server/hash.h"
#include "server/pg_store.h"
#include "tests/pg_cluster.h"
#include "tests/pg_suite.h"
#include "tests/service_util.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;
using meshrig::Error;
using meshrig::ErrorCode;
using meshrig::server::PgStore;
using meshrig::server::StoreOptions;
using meshrig::test::PgCluster;
using meshrig::test::TempDir;
using namespace meshrig::test::service;

namespace {

class BlobDir : public meshrig::test::PgSuite {};
using meshrig::test::PgSuite;

std::unique_ptr<PgStore> open_node(const std::string& url, const fs::path& blobs, const std::string& node) {
  StoreOptions o;
  o.blob_dir = blobs.string();
  o.node = node;
  return std::make_unique<PgStore>(url, o);
}

fs::path blob_file(const fs::path& root, const std::string& h) { return root / "blobs" / h.substr(0, 2) / h; }

std::size_t files_in(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

meshrig::api::Job job_with_mesh(const std::string& id, const std::string& mesh) {
  meshrig::api::Job j;
  j.id = id;
  j.name = "x.off";
  j.format = "off";
  j.mesh_blob = mesh;
  j.mesh_bytes = 1;
  j.cache_key = "k" + id;
  j.created_ms = 1;
  return j;
}

ErrorCode code_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.code();
  }
  return ErrorCode::internal;  // "did not throw" shows as internal in the assertion
}

}  // namespace

// Every service test (tests/service_test.cpp) on PostgreSQL with --blob-dir: each node on a
// fresh database and a blob directory of its own.
TEST_F(BlobDir, TheServiceSuitePassesWithABlobDir) {
  TempDir tmp;
  auto r = meshrig::test::run_service_suite(
      "MESHRIG_TEST_STORE=" + meshrig::test::sh_quote(pg().base_url()) +
      " MESHRIG_TEST_BLOB_DIR=" + meshrig::test::sh_quote((tmp.path() / "blobs").string()));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("[  PASSED  ]"), std::string::npos) << r.out;
  std::size_t files = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(tmp.path() / "blobs", ec)) files += e.is_regular_file();
  EXPECT_GT(files, 0u);  // the blobs really were files
}

// Two nodes on one database and one directory: a pinned blob (being written, not yet in a job
// row) survives the other node's collection; referenced ones too; unreferenced ones go.
TEST_F(BlobDir, PinsInTheDatabaseProtectBlobsFromOtherNodesCollection) {
  TempDir tmp;
  const std::string db = "pins";
  const std::string url = pg().create_db(db);
  const fs::path root = tmp.path() / "shared";
  auto a = open_node(url, root, "a");
  auto b = open_node(url, root, "b");

  const std::string h = a->write_blob("mesh bytes");  // committed and pinned by a
  EXPECT_TRUE(fs::is_regular_file(blob_file(root, h)));
  EXPECT_EQ(scalar(db, "SELECT node FROM blob_pins WHERE sha256 = '" + h + "'"), "a");
  b->collect(h);
  EXPECT_EQ(b->collect_all(), 0u);
  EXPECT_EQ(b->read_blob(h), "mesh bytes");  // b reads a's file

  a->insert(job_with_mesh("j1", h));
  a->unpin(h);  // the job row references it now; the pin row goes
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM blob_pins"), "0");
  b->collect(h);
  EXPECT_TRUE(fs::is_regular_file(blob_file(root, h)));

  const std::string orphan = b->write_blob("never referenced");
  b->unpin(orphan);
  EXPECT_TRUE(b->remove("j1"));  // collects the job's mesh
  EXPECT_FALSE(fs::exists(blob_file(root, h)));
  EXPECT_EQ(a->collect_all(), 1u);  // the orphan
  EXPECT_FALSE(fs::exists(blob_file(root, orphan)));
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM blobs"), "0");  // no bytes in PostgreSQL
  EXPECT_EQ(scalar(db, "SELECT max(version) FROM schema_version"), "3");
}

// The same bytes written on one node over and over while the other node collects them in a
// loop: each write's file is there from its commit until its unpin, every time.
TEST_F(BlobDir, AWriteRacingAnotherNodesCollectionNeverLosesTheFile) {
  TempDir tmp;
  const std::string url = pg().create_db("race");
  const fs::path root = tmp.path() / "shared";
  auto a = open_node(url, root, "a");
  auto b = open_node(url, root, "b");
  const std::string bytes = "the same upload on two nodes";
  const std::string h = meshrig::server::sha256_hex(bytes);
  std::atomic<bool> stop{false};
  std::atomic<int> collections{0};
  std::thread collector([&] {
    while (!stop) {
      b->collect(h);
      ++collections;
    }
  });
  struct Join {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Join() {
      stop = true;
      t.join();
    }
  } join{stop, collector};
  int lost = 0;
  for (int i = 0; i < 150; ++i) {
    EXPECT_EQ(a->write_blob(bytes), h);
    try {
      if (a->read_blob(h) != bytes) ++lost;
    } catch (const Error&) {
      ++lost;  // the file was removed between its commit and its unpin
    }
    a->unpin(h);
  }
  stop = true;
  EXPECT_EQ(lost, 0);
  EXPECT_GT(collections.load(), 10);
  std::printf("[blob-dir] 150 writes raced %d collections on another node: %d lost\n", collections.load(), lost);
}

// A temp file another node is still writing is kept by collect_all; a dead writer's is removed
// once it is older than the grace period; a fresh unlocked one is left for now.
TEST_F(BlobDir, TempFilesOfLiveWritersOnOtherNodesAreKept) {
  TempDir tmp;
  const std::string url = pg().create_db("tmpfiles");
  const fs::path root = tmp.path() / "shared";
  auto a = open_node(url, root, "a");
  auto b = open_node(url, root, "b");
  auto w = a->new_blob();
  ASSERT_TRUE(w->write("partial", 7));
  const auto old = fs::file_time_type::clock::now() - std::chrono::hours(2);
  for (const auto& e : fs::directory_iterator(root / "tmp")) fs::last_write_time(e.path(), old);
  meshrig::test::write_file(root / "tmp" / "dead.part", "left by a node that died");
  fs::last_write_time(root / "tmp" / "dead.part", old);
  meshrig::test::write_file(root / "tmp" / "young.part", "just created");
  EXPECT_EQ(b->collect_all(), 1u);
  EXPECT_FALSE(fs::exists(root / "tmp" / "dead.part"));
  EXPECT_TRUE(fs::exists(root / "tmp" / "young.part"));
  EXPECT_EQ(files_in(root / "tmp"), 2u);  // the live writer's and the young one
  ASSERT_TRUE(w->write(" and the rest", 13));
  const std::string h = w->commit();
  EXPECT_EQ(a->read_blob(h), "partial and the rest");
  w.reset();
  EXPECT_EQ(files_in(root / "tmp"), 1u);
}

// Every read checks the hash: a changed or truncated file is an io_error, never served.
TEST_F(BlobDir, CorruptOrTruncatedFilesAreRefused) {
  TempDir tmp;
  const std::string url = pg().create_db("corrupt");
  const fs::path root = tmp.path() / "shared";
  auto a = open_node(url, root, "a");
  const std::string bytes(100000, 'm');
  const std::string h = a->write_blob(bytes);
  std::string flipped = bytes;
  flipped[5000] = 'n';
  meshrig::test::write_file(blob_file(root, h), flipped);
  EXPECT_EQ(code_of([&] { a->read_blob(h); }), ErrorCode::io_error);
  fs::resize_file(blob_file(root, h), 4096);
  EXPECT_EQ(code_of([&] { a->read_blob(h); }), ErrorCode::io_error);
  fs::remove(blob_file(root, h));
  EXPECT_EQ(code_of([&] { a->read_blob(h); }), ErrorCode::io_error);
}

// Nodes of one database must agree on where the blobs are: without --blob-dir, or with a
// directory that is not the shared one, a node is refused at start.
TEST_F(BlobDir, NodesThatDisagreeOnTheBlobLocationAreRefused) {
  TempDir tmp;
  const std::string url = pg().create_db("agree");
  auto a = open_node(url, tmp.path() / "shared", "a");
  StoreOptions in_db;
  EXPECT_EQ(code_of([&] { PgStore s(url, in_db); }), ErrorCode::invalid_options);
  EXPECT_EQ(code_of([&] { open_node(url, tmp.path() / "local-not-shared", "b"); }), ErrorCode::invalid_options);
  EXPECT_NO_THROW(open_node(url, tmp.path() / "shared", "c"));
  // A database that keeps its blobs in PostgreSQL refuses --blob-dir.
  const std::string url2 = pg().create_db("indb");
  { PgStore s(url2, in_db); }
  EXPECT_EQ(code_of([&] { open_node(url2, tmp.path() / "other", "d"); }), ErrorCode::invalid_options);
}

// meshrig processes: two API nodes and workers on one database and one blob directory. A job
// sent to A is served byte-identically by B; a worker killed with -9 mid-job is replaced; no
// blob bytes in PostgreSQL; a corrupted file is a 500 on both nodes; a deleted job's files go.
TEST_F(BlobDir, TwoApiNodesAndWorkersShareOneBlobDirectory) {
  TempDir tmp;
  const std::string db = "nodes";
  const fs::path root = tmp.path() / "shared";
  std::vector<std::string> common = {"--store", pg().create_db(db), "--lease-ms", "1500", "--blob-dir",
                                     root.string()};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), common.begin(), common.end());
    return extra;
  };
  Server a(tmp.path() / "a", with({"--workers", "0"}));
  Server b(tmp.path() / "b", with({"--workers", "0"}));
  EXPECT_NE(a.log().find("blob_dir=" + root.string()), std::string::npos) << a.log();
  auto ca = a.client();
  auto cb = b.client();

  auto w1 = std::make_unique<Server>(tmp.path() / "w1", with({"--job-delay-ms", "20000"}), "worker");
  auto r = upload(ca, hand(), "?format=off&name=first.off");
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = body_json(r)["id"];
  json j = wait_job(cb, id, [](const json& x) { return x["state"] == "running"; }, 20);
  ASSERT_EQ(j["state"], "running") << j.dump();
  EXPECT_EQ(w1->stop(SIGKILL), -SIGKILL);
  const auto t0 = Clock::now();
  Server w2(tmp.path() / "w2", with({}), "worker");
  j = wait_job(ca, id, terminal, 90);
  ASSERT_TRUE(terminal(j)) << j.dump();
  const double took = seconds_since(t0);
  EXPECT_EQ(j["attempts"], 2);
  const bool rigged = !pipeline_missing(j);
  if (rigged) {
    EXPECT_EQ(j["state"], "succeeded") << j.dump();
  }
  std::printf("[blob-dir] kill -9 recovery: the job finished %.1f s after the worker died (lease 1.5 s)\n", took);

  EXPECT_EQ(cb.Get(("/api/v1/jobs/" + id + "/mesh").c_str())->body, hand());
  std::size_t result_bytes = 0;
  if (rigged) {
    for (const char* out : {"skeleton.json", "rig.dae", "rig.glb"}) {
      auto da = ca.Get(("/api/v1/jobs/" + id + "/" + out).c_str());
      auto dbb = cb.Get(("/api/v1/jobs/" + id + "/" + out).c_str());
      ASSERT_EQ(da->status, 200) << out;
      ASSERT_EQ(dbb->status, 200) << out;
      EXPECT_FALSE(da->body.empty());
      EXPECT_EQ(da->body, dbb->body) << out;
      result_bytes += da->body.size();
    }
    EXPECT_EQ(files_in(root / "blobs"), 4u);  // the mesh and three results
  }
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM blobs"), "0");
  // Every pin is released once its job row is written (the worker's just after finish()).
  for (int i = 0; i < 100 && scalar(db, "SELECT count(*) FROM blob_pins") != "0"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM blob_pins"), "0");
  EXPECT_EQ(files_in(root / "tmp"), 0u);  // w1's partial results (if any) are not blobs
  std::printf("[blob-dir] %zu blob files, %zu result bytes, 0 blob rows in PostgreSQL\n", files_in(root / "blobs"),
              result_bytes);

  // A second job sent to B (its mesh differs by a comment) is served by A.
  std::string id2 = body_json(upload(cb, hand() + "# two\n", "?format=off&name=second.off"))["id"];
  json j2 = wait_job(ca, id2, terminal, 60);
  ASSERT_TRUE(terminal(j2)) << j2.dump();
  EXPECT_EQ(ca.Get(("/api/v1/jobs/" + id2 + "/mesh").c_str())->body, hand() + "# two\n");

  // A corrupted file is refused on both nodes, never served.
  const std::string mesh_blob = scalar(db, "SELECT mesh_blob FROM jobs WHERE id = '" + id + "'");
  meshrig::test::write_file(blob_file(root, mesh_blob), "broken");
  for (auto* c : {&ca, &cb}) {
    auto bad = c->Get(("/api/v1/jobs/" + id + "/mesh").c_str());
    EXPECT_EQ(bad->status, 500);
    EXPECT_EQ(error_code(bad), "io_error");
  }

  // Deleting a job (on B) removes its files from the shared directory; the other job's
  // (results with the same bytes included) stay.
  auto blobs_of = [&](const std::string& job) {
    std::string rows = scalar(db, "SELECT mesh_blob FROM jobs WHERE id = '" + job +
                                      "' UNION SELECT blob FROM results WHERE job_id = '" + job + "'");
    std::set<std::string> out;
    std::istringstream in(rows);
    for (std::string line; std::getline(in, line);) out.insert(line);
    return out;
  };
  const auto first = blobs_of(id), second = blobs_of(id2);
  EXPECT_EQ(first.size(), rigged ? 4u : 1u);
  ASSERT_EQ(cb.Delete(("/api/v1/jobs/" + id).c_str())->status, 204);
  for (const auto& h : first) EXPECT_EQ(fs::exists(blob_file(root, h)), second.count(h) == 1) << h;
  EXPECT_EQ(files_in(root / "blobs"), second.size());
  EXPECT_EQ(ca.Get(("/api/v1/jobs/" + id2 + "/mesh").c_str())->status, 200);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM jobs"), "1");
}

// The blob directory on a small filesystem that fills up: uploads get 507 no_space, and once
// space is back they work again.
TEST_F(BlobDir, AFullBlobDirectoryGives507) {
  TempDir tmp;
  const fs::path root = tmp.path() / "shared";
  fs::create_directories(root);
  if (::mount("meshrig-test", root.c_str(), "tmpfs", 0, "size=2m") != 0)
    GTEST_SKIP() << "cannot mount a size-limited tmpfs here (" << std::strerror(errno) << "); needs root";
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{root};
  Server a(tmp.path() / "a",
           {"--store", pg().create_db("diskfull"), "--blob-dir", root.string(), "--workers", "0"});
  auto c = a.client();
  ASSERT_EQ(upload(c, hand())->status, 202);
  const fs::path ballast = root / "ballast";
  {
    std::FILE* f = std::fopen(ballast.c_str(), "wb");
    std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
    }
    std::fclose(f);
  }
  auto r = upload(c, hand() + "# full\n", "?format=off&name=full.off");
  EXPECT_EQ(r->status, 507) << r->body;
  EXPECT_EQ(error_code(r), "no_space") << r->body;
  fs::remove(ballast);
  EXPECT_EQ(upload(c, hand() + "# again\n", "?format=off&name=again.off")->status, 202);
  EXPECT_EQ(files_in(root / "tmp"), 0u);
}

// The same 16 MiB blob stored both ways gives the same hash and bytes back; prints the write
// and read times of each (the README's numbers).
TEST_F(BlobDir, FilesAndDatabaseBlobsAgreeAndTheirSpeedIsPrinted) {
  TempDir tmp;
  std::string bytes(16u << 20, '\0');
  std::uint64_t x = 88172645463325252ull;
  for (char& ch : bytes) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    ch = static_cast<char>(x);
  }
  auto files = open_node(pg().create_db("speedfiles"), tmp.path() / "shared", "f");
  PgStore in_db(pg().create_db("speeddb"), StoreOptions{});
  auto time_s = [](const std::function<void()>& fn) {
    auto t0 = Clock::now();
    fn();
    return seconds_since(t0);
  };
  std::string hf, hd, rf, rd;
  const double wf = time_s([&] { hf = files->write_blob(bytes); });
  const double wd = time_s([&] { hd = in_db.write_blob(bytes); });
  const double readf = time_s([&] { rf = files->read_blob(hf); });
  const double readd = time_s([&] { rd = in_db.read_blob(hd); });
  EXPECT_EQ(hf, hd);
  EXPECT_TRUE(rf == bytes);
  EXPECT_TRUE(rd == bytes);
  std::printf("[blob-dir] 16 MiB blob: --blob-dir write %.0f ms, read %.0f ms; in PostgreSQL write %.0f ms, "
              "read %.0f ms\n",
              wf * 1e3, readf * 1e3, wd * 1e3, readd * 1e3);
}

// A cache hit pins the reused results in the database (for the new job's record to come):
// deleting the old job meanwhile keeps them. A hit whose result file is gone is no hit.
TEST_F(BlobDir, CachedResultsArePinnedAndMustBePresent) {
  TempDir tmp;
  const std::string db = "cache";
  const std::string url = pg().create_db(db);
  const fs::path root = tmp.path() / "shared";
  auto a = open_node(url, root, "a");
  auto b = open_node(url, root, "b");
  auto succeeded = [&](const std::string& id, const std::string& key, const std::string& tag) {
    meshrig::api::Job j = job_with_mesh(id, a->write_blob("mesh " + tag));
    j.state = meshrig::api::JobState::succeeded;
    j.cache_key = key;
    for (const auto& out : j.options.outputs) j.results[out] = a->write_blob(out + " of " + tag);
    a->insert(j);
    a->unpin(j.mesh_blob);
    for (const auto& [name, h] : j.results) a->unpin(h);
    return j;
  };
  const auto j1 = succeeded("c1", "key1", "one");
  ASSERT_FALSE(j1.results.empty());
  auto hit = b->find_cached("key1");
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->id, "c1");
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM blob_pins WHERE node = 'b:cache'"), std::to_string(j1.results.size()));
  EXPECT_TRUE(a->remove("c1"));
  EXPECT_FALSE(fs::exists(blob_file(root, j1.mesh_blob)));
  for (const auto& [name, h] : j1.results) EXPECT_TRUE(fs::exists(blob_file(root, h))) << name;

  const auto j2 = succeeded("c2", "key2", "two");
  fs::remove(blob_file(root, j2.results.begin()->second));
  EXPECT_FALSE(b->find_cached("key2"));
}
