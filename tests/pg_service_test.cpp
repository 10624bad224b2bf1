// meshrig on PostgreSQL: the whole service suite against a real cluster, then several nodes
// (two API nodes, workers) on one database: shared jobs, kill -9 mid-job, cross-node cancel.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "tests/pg_cluster.h"
#include "tests/pg_suite.h"
#include "tests/service_util.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;
using meshrig::test::PgCluster;
using meshrig::test::TempDir;
using namespace meshrig::test::service;

namespace {

class Postgres : public meshrig::test::PgSuite {};
using meshrig::test::PgSuite;

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

// Every service test (tests/service_test.cpp), each node on a fresh database of this cluster.
TEST_F(Postgres, TheServiceSuitePassesOnPostgres) {
  auto r = meshrig::test::run_service_suite("MESHRIG_TEST_STORE=" + meshrig::test::sh_quote(pg().base_url()));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("[  PASSED  ]"), std::string::npos) << r.out;
}

TEST_F(Postgres, TwoApiNodesAndWorkersShareJobsAndSurviveKillDashNine) {
  TempDir tmp;
  const std::string db = "multi";
  std::vector<std::string> common = {"--store", pg().create_db(db), "--lease-ms", "1500"};
  Server a(tmp.path() / "a", common + std::vector<std::string>{"--workers", "0"});
  Server b(tmp.path() / "b", common + std::vector<std::string>{"--workers", "0"});
  auto ca = a.client();
  auto cb = b.client();
  EXPECT_EQ(ca.Get("/readyz")->status, 200);  // an API-only node takes jobs

  // No worker yet: a job submitted to A waits, and B sees it.
  auto r = upload(ca, hand(), "?format=off&name=first.off");
  ASSERT_EQ(r->status, 202) << r->body;
  std::string id = body_json(r)["id"];
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(get_job(cb, id)["state"], "queued");
  EXPECT_NE(cb.Get("/metrics")->body.find("meshrig_queue_depth 1"), std::string::npos);

  // A worker node takes it; kill -9 it in the middle of the job.
  auto w1 = std::make_unique<Server>(tmp.path() / "w1", common + std::vector<std::string>{"--job-delay-ms", "20000"},
                                     "worker");
  json j = wait_job(cb, id, [](const json& x) { return x["state"] == "running"; }, 20);
  ASSERT_EQ(j["state"], "running") << j.dump();
  EXPECT_EQ(j["attempts"], 1);
  EXPECT_EQ(w1->stop(SIGKILL), -SIGKILL);

  // Another worker claims it again once the lease ran out, and finishes it.
  auto t0 = Clock::now();
  Server w2(tmp.path() / "w2", common + std::vector<std::string>{"--job-delay-ms", "3000"}, "worker");
  j = wait_job(ca, id, terminal, 90);
  ASSERT_TRUE(terminal(j)) << j.dump();
  double took = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(j["attempts"], 2);
  bool rigged = !pipeline_missing(j);
  if (rigged) {
    EXPECT_EQ(j["state"], "succeeded") << j.dump();
  }
  std::printf("kill -9 recovery: the job finished %.1f s after the worker died (lease 1.5 s, job delay 3 s)\n", took);

  // The same bytes from either API node; stored exactly once.
  EXPECT_EQ(cb.Get(("/api/v1/jobs/" + id + "/mesh").c_str())->body, hand());
  if (rigged) {
    for (const char* out : {"skeleton.json", "rig.dae", "rig.glb"}) {
      auto da = ca.Get(("/api/v1/jobs/" + id + "/" + out).c_str());
      auto dbb = cb.Get(("/api/v1/jobs/" + id + "/" + out).c_str());
      ASSERT_EQ(da->status, 200) << out;
      EXPECT_FALSE(da->body.empty());
      EXPECT_EQ(da->body, dbb->body) << out;
    }
    EXPECT_EQ(scalar(db, "SELECT count(*) FROM results WHERE job_id = '" + id + "'"), "3");
  }

  // A job submitted to B runs on w2 and A serves it; a cancel sent to A stops it on w2.
  std::string id2 = body_json(upload(cb, hand(), "?format=off&name=second.off"))["id"];
  json j2 = wait_job(ca, id2, terminal, 60);
  ASSERT_TRUE(terminal(j2)) << j2.dump();
  EXPECT_EQ(j2["attempts"], 1);
  std::string id3 = body_json(upload(cb, hand(), "?format=off&name=third.off"))["id"];
  wait_job(ca, id3, [](const json& x) { return x["state"] == "running"; }, 20);
  auto tc = Clock::now();
  ASSERT_EQ(ca.Post(("/api/v1/jobs/" + id3 + "/cancel").c_str(), "", "text/plain")->status, 200);
  json j3 = wait_job(cb, id3, terminal, 10);
  EXPECT_EQ(j3["state"], "canceled") << j3.dump();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - tc).count(), 3.0);

  // A worker frozen mid-job (SIGSTOP) loses its lease; another one finishes the job; thawed,
  // the frozen one finds the job is not its own any more and records nothing.
  std::string id4 = body_json(upload(cb, hand(), "?format=off&name=fourth.off"))["id"];
  wait_job(ca, id4, [](const json& x) { return x["state"] == "running"; }, 20);
  ASSERT_EQ(::kill(w2.pid(), SIGSTOP), 0);
  Server w3(tmp.path() / "w3", common, "worker");
  json j4 = wait_job(ca, id4, terminal, 60);
  ::kill(w2.pid(), SIGCONT);
  ASSERT_TRUE(terminal(j4)) << j4.dump();
  EXPECT_EQ(j4["attempts"], 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // w2 wakes up, renews, gives up
  json after = get_job(cb, id4);
  EXPECT_EQ(after["state"], j4["state"]);
  EXPECT_EQ(after["finished_at"], j4["finished_at"]) << after.dump();
  for (const char* st : {"succeeded", "failed"})  // w2 logs an outcome only when its finish() was kept
    EXPECT_EQ(w2.log().find("job=" + id4 + " state=" + st), std::string::npos) << w2.log();
  if (rigged) {
    EXPECT_EQ(scalar(db, "SELECT count(*) FROM results WHERE job_id = '" + id4 + "'"), "3");
  }

  // Nothing lost, nothing twice: four jobs, none left running, no duplicate result rows.
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM jobs"), "4");
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM jobs WHERE state IN ('queued', 'running')"), "0");
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM (SELECT job_id, name FROM results GROUP BY 1, 2 HAVING count(*) > 1) d"),
            "0");
  EXPECT_EQ(scalar(db, "SELECT max(version) FROM schema_version"), "3");
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM schema_version"), "3");  // four nodes started, each migration once

  // A blob whose bytes no longer match its hash is not served.
  std::string mesh_blob = scalar(db, "SELECT mesh_blob FROM jobs WHERE id = '" + id + "'");
  ASSERT_EQ(pg().sql(db, "UPDATE blobs SET data = 'broken'::bytea WHERE sha256 = '" + mesh_blob + "'").exit_code, 0);
  auto bad = ca.Get(("/api/v1/jobs/" + id + "/mesh").c_str());
  EXPECT_EQ(bad->status, 500);
  EXPECT_EQ(error_code(bad), "io_error");
}

TEST_F(Postgres, BadStoreUrlsAndWorkerWithoutSharedStoreAreClearErrors) {
  using meshrig::test::run;
  using meshrig::test::sh_quote;
  std::string bin = sh_quote(meshrig::test::meshrig_bin().string());
  auto w = run(bin + " worker --workers 1");
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_NE(w.err.find("needs a shared --store"), std::string::npos) << w.err;
  auto s0 = run(bin + " serve --workers 0 --port 0");
  EXPECT_EQ(s0.exit_code, 2);
  EXPECT_NE(s0.err.find("--workers 0"), std::string::npos) << s0.err;
  auto bad = run(bin + " serve --store mysql://x --port 0");
  EXPECT_EQ(bad.exit_code, 2);
  // No such database: io_error, and the password is not echoed.
  auto down = run(bin + " worker --store " + sh_quote("postgresql://meshrig:hunter2@127.0.0.1:" +
                                                      std::to_string(pg().port()) + "/nope"));
  EXPECT_EQ(down.exit_code, 1);
  EXPECT_NE(down.err.find("io_error"), std::string::npos) << down.err;
  EXPECT_EQ(down.err.find("hunter2"), std::string::npos) << down.err;
}
