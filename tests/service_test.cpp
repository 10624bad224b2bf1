// `meshrig serve` end to end: the real executable on a loopback port, driven over HTTP.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fcntl.h>
#include <filesystem>
#include <functional>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/service_util.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;
using meshrig::test::mesh_path;
using meshrig::test::read_file;
using meshrig::test::TempDir;
using Clock = std::chrono::steady_clock;

using namespace meshrig::test::service;

TEST(Service, HealthReadyMetricsAndUnknownRoutes) {
  TempDir tmp;
  Server s(tmp.path() / "data");
  auto c = s.client();
  auto h = c.Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  auto r = c.Get("/readyz");
  EXPECT_EQ(r->status, 200);
  auto nf = c.Get("/api/v1/nope");
  EXPECT_EQ(nf->status, 404);
  EXPECT_EQ(error_code(nf), "not_found");
  auto nj = c.Get("/api/v1/jobs/0123456789abcdef0123456789abcdef");
  EXPECT_EQ(nj->status, 404);
  EXPECT_EQ(error_code(nj), "not_found");
  auto bad_id = c.Get("/api/v1/jobs/..%2F..%2Fetc");
  EXPECT_EQ(bad_id->status, 404);
  auto m = c.Get("/metrics");
  ASSERT_EQ(m->status, 200);
  EXPECT_NE(m->get_header_value("Content-Type").find("text/plain"), std::string::npos);
  for (const char* name : {"meshrig_jobs{state=\"queued\"}", "meshrig_queue_depth", "meshrig_job_duration_seconds_bucket",
                           "meshrig_http_requests_total{status=\"404\"}"})
    EXPECT_NE(m->body.find(name), std::string::npos) << name;
  EXPECT_EQ(c.Patch("/api/v1/jobs", "", "text/plain")->status, 405);
  EXPECT_TRUE(c.Get("/")->get_header_value("Access-Control-Allow-Origin").empty());  // CORS off by default
}

TEST(Service, WholeFlowEventsDownloadsAndCache) {
  TempDir tmp;
  Server s(tmp.path() / "data");
  auto c = s.client();
  std::string mesh = hand();
  auto r = upload_multipart(c, mesh, "hand.off", R"({"max_influences": 4, "detail": 0.5, "up_axis": "y"})");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  json job = body_json(r);
  std::string id = job["id"];
  EXPECT_EQ(id.size(), 32u);
  EXPECT_EQ(r->get_header_value("Location"), "/api/v1/jobs/" + id);
  EXPECT_EQ(job["name"], "hand.off");
  EXPECT_EQ(job["format"], "off");

  // Follow the events to the end.
  std::string buf;
  std::vector<json> events;
  auto ev = c.Get(("/api/v1/jobs/" + id + "/events").c_str(), [&](const char* d, size_t n) {
    buf.append(d, n);
    size_t end;
    while ((end = buf.find("\n\n")) != std::string::npos) {
      std::string block = buf.substr(0, end);
      buf.erase(0, end + 2);
      auto p = block.find("data: ");
      if (p != std::string::npos) events.push_back(json::parse(block.substr(p + 6), nullptr, false));
    }
    return true;
  });
  ASSERT_TRUE(ev);
  EXPECT_EQ(ev->status, 200);
  EXPECT_EQ(ev->get_header_value("Content-Type"), "text/event-stream");
  ASSERT_FALSE(events.empty());
  json last = events.back();
  EXPECT_TRUE(terminal(last)) << last.dump();
  job = get_job(c, id);
  EXPECT_EQ(job["state"], last["state"]);

  auto mesh_back = c.Get(("/api/v1/jobs/" + id + "/mesh").c_str());
  ASSERT_EQ(mesh_back->status, 200);
  EXPECT_EQ(mesh_back->body, mesh);
  EXPECT_NE(mesh_back->get_header_value("Content-Disposition").find("hand.off"), std::string::npos);

  ASSERT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_DOUBLE_EQ(job["progress"].get<double>(), 1.0);
  EXPECT_FALSE(job["stage_seconds"].empty());
  std::map<std::string, std::string> files;
  for (const auto& [name, type] : std::vector<std::pair<std::string, std::string>>{
           {"skeleton.json", "application/json"}, {"rig.dae", "model/vnd.collada+xml"}, {"rig.glb", "model/gltf-binary"}}) {
    auto d = c.Get(("/api/v1/jobs/" + id + "/" + name).c_str());
    ASSERT_EQ(d->status, 200) << name;
    EXPECT_EQ(d->get_header_value("Content-Type"), type);
    EXPECT_NE(d->get_header_value("Content-Disposition").find("attachment; filename=\"hand"), std::string::npos);
    EXPECT_FALSE(d->body.empty());
    files[name] = d->body;
  }
  EXPECT_EQ(files["rig.glb"].substr(0, 4), "glTF");
  json sk = json::parse(files["skeleton.json"], nullptr, false);
  EXPECT_TRUE(sk.is_object());

  // The .dae validates against the COLLADA 1.5 schema.
  fs::path dae = tmp.path() / "hand.dae";
  meshrig::test::write_file(dae, files["rig.dae"]);
  auto v = meshrig::test::run(meshrig::test::sh_quote((meshrig::test::shared_dir() / "collada" / "validate").string()) +
                              " " + meshrig::test::sh_quote(dae.string()));
  EXPECT_EQ(v.exit_code, 0) << v.err;

  // Same as the CLI, byte for byte.
  {
    fs::path out = tmp.path() / "cli";
    auto rr = meshrig::test::run(meshrig::test::sh_quote(meshrig::test::meshrig_bin().string()) + " rig " +
                                 meshrig::test::sh_quote(mesh_path("hand.off").string()) + " -o " +
                                 meshrig::test::sh_quote(out.string()));
    ASSERT_EQ(rr.exit_code, 0) << rr.err;
    int compared = 0;
    for (const auto& e : fs::directory_iterator(out)) {
      ++compared;
      std::string fname = e.path().filename().string();
      std::string bytes = read_file(e.path());
      if (fname.size() > 14 && fname.substr(fname.size() - 14) == ".skeleton.json") { EXPECT_EQ(bytes, files["skeleton.json"]); }
      else if (e.path().extension() == ".dae") { EXPECT_EQ(bytes, files["rig.dae"]); }
      else if (e.path().extension() == ".glb") { EXPECT_EQ(bytes, files["rig.glb"]); }
      else { --compared; }
    }
    EXPECT_GE(compared, 1) << "meshrig rig wrote nothing to compare";
  }

  // The same upload with the same options is answered from the stored result.
  auto again = upload_multipart(c, mesh, "hand.off", R"({"detail": 0.5, "max_influences": 4})");
  ASSERT_EQ(again->status, 202);
  json cached = body_json(again);
  EXPECT_EQ(cached["state"], "succeeded");
  EXPECT_TRUE(cached["cached"].get<bool>());
  EXPECT_EQ(c.Get(("/api/v1/jobs/" + cached["id"].get<std::string>() + "/rig.glb").c_str())->body, files["rig.glb"]);

  // Edited skeleton -> a new job that re-skins the original mesh.
  auto put = c.Put(("/api/v1/jobs/" + id + "/skeleton").c_str(), files["skeleton.json"], "application/json");
  ASSERT_EQ(put->status, 202) << put->body;
  json reskin = body_json(put);
  EXPECT_EQ(reskin["kind"], "reskin");
  EXPECT_EQ(reskin["parent_id"], id);
  json done = wait_job(c, reskin["id"], terminal);
  EXPECT_EQ(done["state"], "succeeded") << done.dump();
  auto bad_skel = c.Put(("/api/v1/jobs/" + id + "/skeleton").c_str(), "{\"joints\": 3}", "application/json");
  EXPECT_EQ(bad_skel->status, 422);
  EXPECT_EQ(error_code(bad_skel), "invalid_skeleton");

  // Listing: newest first, paginated.
  auto l1 = body_json(c.Get("/api/v1/jobs?limit=2"));
  ASSERT_EQ(l1["jobs"].size(), 2u);
  EXPECT_EQ(l1["jobs"][0]["id"], reskin["id"]);
  ASSERT_TRUE(l1["next"].is_string());
  auto l2 = body_json(c.Get(l1["next"].get<std::string>().c_str()));
  ASSERT_EQ(l2["jobs"].size(), 1u);
  EXPECT_EQ(l2["jobs"][0]["id"], id);
  EXPECT_TRUE(l2["next"].is_null());
}

TEST(Service, RequestErrorsHaveTheirStatusAndCode) {
  TempDir tmp;
  Server s(tmp.path() / "data", {"--max-upload-mb", "1"});
  auto c = s.client();
  std::string mesh = hand();
  auto e415 = upload(c, mesh, "?format=xyz");
  EXPECT_EQ(e415->status, 415);
  EXPECT_EQ(error_code(e415), "unsupported_format");
  auto e400 = upload_multipart(c, mesh, "hand.off", R"({"max_influences": 99})");
  EXPECT_EQ(e400->status, 400);
  EXPECT_EQ(error_code(e400), "invalid_options");
  EXPECT_EQ(error_code(upload_multipart(c, mesh, "hand.off", R"({"colour": 1})")), "invalid_options");
  EXPECT_EQ(error_code(upload_multipart(c, mesh, "hand.off", "{not json")), "invalid_options");
  EXPECT_EQ(upload(c, "", "?format=off")->status, 400);
  httplib::MultipartFormDataItems no_mesh = {{"options", "{}", "", "application/json"}};
  auto e400b = c.Post("/api/v1/jobs", no_mesh);
  EXPECT_EQ(e400b->status, 400);
  EXPECT_EQ(error_code(e400b), "bad_request");

  // 413: a declared length over the limit, and a chunked body that grows over it.
  std::string big(1'500'000, 'x');
  auto e413 = upload(c, big);
  ASSERT_TRUE(e413);
  EXPECT_EQ(e413->status, 413);
  EXPECT_EQ(error_code(e413), "too_large");
  auto c2 = s.client();
  size_t sent = 0;
  auto e413c = c2.Post("/api/v1/jobs?format=off", [&](size_t, httplib::DataSink& sink) {
    if (sent >= 3'000'000) { sink.done(); return true; }
    std::string chunk(64 * 1024, 'y');
    sent += chunk.size();
    return sink.write(chunk.data(), chunk.size());
  }, "application/octet-stream");
  ASSERT_TRUE(e413c);
  EXPECT_EQ(e413c->status, 413);
  EXPECT_EQ(error_code(e413c), "too_large");
  // curl sends Expect: 100-continue for a large body: refused before it is sent.
  fs::path bigf = tmp.path() / "big.off";
  meshrig::test::write_file(bigf, std::string(3'000'000, 'z'));
  auto cr = meshrig::test::run("curl -s -o /dev/null -w '%{http_code}' --data-binary @" +
                               meshrig::test::sh_quote(bigf.string()) + " 'http://127.0.0.1:" +
                               std::to_string(s.port()) + "/api/v1/jobs?format=off'");
  EXPECT_EQ(cr.out, "413");
  // Nothing of the refused uploads stays in the temp folder (when blobs are files).
  if (!blob_root(tmp.path() / "data").empty()) {
    EXPECT_TRUE(fs::is_empty(blob_root(tmp.path() / "data") / "tmp"));
  }
  // The server still answers.
  EXPECT_EQ(c.Get("/healthz")->status, 200);
}

TEST(Service, MeshThePipelineCannotTakeFailsWith422Code) {
  TempDir tmp;
  Server s(tmp.path() / "data");
  auto c = s.client();
  auto r = upload(c, read_file(mesh_path("hard/fold.off")), "?name=fold.off");
  ASSERT_EQ(r->status, 202);
  std::string id = body_json(r)["id"];
  json j = wait_job(c, id, terminal);
  EXPECT_EQ(j["state"], "failed");
  EXPECT_EQ(j["error"]["code"], "open_mesh") << j.dump();
  EXPECT_EQ(j["error"]["status"], 422);
  auto d = c.Get(("/api/v1/jobs/" + id + "/rig.dae").c_str());
  EXPECT_EQ(d->status, 422);
  EXPECT_EQ(error_code(d), "open_mesh");
  // Bytes that are no mesh at all.
  auto g = upload(c, "this is not a mesh\n", "?format=off");
  json gj = wait_job(c, body_json(g)["id"], terminal);
  EXPECT_EQ(gj["state"], "failed");
  EXPECT_EQ(gj["error"]["status"], 422) << gj.dump() << s.log();
}

// Hole filling is opt-in per job: pig.off (7 holes) fails with open_mesh, and the message
// names the option; with fill_holes it rigs and skeleton.json tells what was filled.
TEST(Service, FillHolesOptionRigsAnOpenMesh) {
  TempDir tmp;
  Server s(tmp.path() / "data");
  auto c = s.client();
  const std::string pig = read_file(mesh_path("hard/pig.off"));
  json j = wait_job(c, body_json(upload(c, pig, "?name=pig.off"))["id"], terminal);
  EXPECT_EQ(j["state"], "failed");
  EXPECT_EQ(j["error"]["code"], "open_mesh");
  EXPECT_NE(j["error"]["message"].get<std::string>().find("fill_holes"), std::string::npos) << j.dump();

  auto r = upload(c, pig, "?name=pig.off&fill_holes=true");
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(body_json(r)["options"]["fill_holes"], 200);
  j = wait_job(c, body_json(r)["id"], terminal);
  ASSERT_EQ(j["state"], "succeeded") << j.dump();
  EXPECT_EQ(j["fill_holes"]["holes_filled"], 7) << j.dump();
  EXPECT_EQ(j["fill_holes"]["edges_filled"], 55);
  // The same upload again is answered from the stored result, with the same counts.
  const json again = body_json(upload(c, pig, "?name=pig.off&fill_holes=true"));
  EXPECT_EQ(again["cached"], true);
  EXPECT_EQ(again["fill_holes"]["holes_filled"], 7) << again.dump();
  auto sk = c.Get(("/api/v1/jobs/" + j["id"].get<std::string>() + "/skeleton.json").c_str());
  ASSERT_EQ(sk->status, 200);
  const json doc = json::parse(sk->body);
  EXPECT_EQ(doc["mesh"]["vertices"], 468);  // the mesh as uploaded
  EXPECT_EQ(doc["mesh"]["holes_filled"], 7);
  EXPECT_EQ(doc["mesh"]["hole_edges_filled"], 55);

  // A limit below pig's largest hole leaves it open; a limit under 3 is refused.
  j = wait_job(c, body_json(upload_multipart(c, pig, "pig.off", R"({"fill_holes": 8})"))["id"], terminal);
  EXPECT_EQ(j["error"]["code"], "open_mesh");
  EXPECT_NE(j["error"]["message"].get<std::string>().find("left after filling"), std::string::npos);
  r = upload_multipart(c, pig, "pig.off", R"({"fill_holes": 2})");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(error_code(r), "invalid_options");
}

// options.extraction: "qem" rigs with the QEM proxy (another skeleton than the default
// "stable"), is echoed, keys the result cache apart from the default; "default" (its name
// until session 7) is read as "qem"; other names are 400.
TEST(Service, ExtractionOptionIsAppliedEchoedAndCachedApart) {
  TempDir tmp;
  Server s(tmp.path() / "data");
  auto c = s.client();
  const std::string homer = read_file(mesh_path("homer.off"));
  auto r = upload(c, homer, "?name=homer.off&extraction=qem&outputs=skeleton.json");
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(body_json(r)["options"]["extraction"], "qem");
  const json st = wait_job(c, body_json(r)["id"], terminal);
  ASSERT_EQ(st["state"], "succeeded") << st.dump();
  const json df = wait_job(c, body_json(upload(c, homer, "?name=homer.off&outputs=skeleton.json"))["id"], terminal);
  ASSERT_EQ(df["state"], "succeeded") << df.dump();
  EXPECT_EQ(df["cached"], false);
  EXPECT_EQ(df["options"]["extraction"], "stable");
  auto skeleton = [&](const json& job) {
    auto g = c.Get(("/api/v1/jobs/" + job["id"].get<std::string>() + "/skeleton.json").c_str());
    EXPECT_EQ(g->status, 200);
    return json::parse(g->body)["joints"];
  };
  EXPECT_NE(skeleton(st), skeleton(df));
  const json again = body_json(upload_multipart(
      c, homer, "homer.off", R"({"extraction": "default", "outputs": ["skeleton.json"]})"));
  EXPECT_EQ(again["options"]["extraction"], "qem") << again.dump();
  EXPECT_EQ(again["cached"], true) << again.dump();
  EXPECT_EQ(skeleton(again), skeleton(st));
  for (const char* bad : {R"({"extraction": "fast"})", R"({"extraction": 1})"}) {
    auto e = upload_multipart(c, homer, "homer.off", bad);
    EXPECT_EQ(e->status, 400) << bad;
    EXPECT_EQ(error_code(e), "invalid_options") << bad;
  }
}

TEST(Service, NotFinishedIs409AndQueueFullIs429) {
  TempDir tmp;
  Server s(tmp.path() / "data", {"--workers", "1", "--queue-capacity", "1", "--job-delay-ms", "3000"});
  auto c = s.client();
  std::string mesh = hand();
  auto a = upload(c, mesh, "?format=off&name=a.off");
  ASSERT_EQ(a->status, 202);
  std::string id = body_json(a)["id"];
  wait_job(c, id, [](const json& j) { return j["state"] == "running"; });
  auto d = c.Get(("/api/v1/jobs/" + id + "/skeleton.json").c_str());
  EXPECT_EQ(d->status, 409);
  EXPECT_EQ(error_code(d), "not_finished");
  auto b = upload(c, mesh, "?format=off&name=b.off");
  ASSERT_EQ(b->status, 202);
  auto full = upload(c, mesh, "?format=off&name=c.off");
  EXPECT_EQ(full->status, 429);
  EXPECT_EQ(error_code(full), "queue_full");
  EXPECT_FALSE(full->get_header_value("Retry-After").empty());
}

TEST(Service, CancelStopsARunningJobWithinASecond) {
  TempDir tmp;
  Server s(tmp.path() / "data", {"--job-delay-ms", "20000"});
  auto c = s.client();
  auto r = upload(c, hand());
  std::string id = body_json(r)["id"];
  wait_job(c, id, [](const json& j) { return j["state"] == "running"; });
  auto t0 = Clock::now();
  auto cr = c.Post(("/api/v1/jobs/" + id + "/cancel").c_str(), "", "text/plain");
  ASSERT_EQ(cr->status, 200);
  json j = wait_job(c, id, terminal, 5);
  double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(j["state"], "canceled");
  EXPECT_LT(secs, 1.0);
  EXPECT_EQ(c.Get(("/api/v1/jobs/" + id + "/rig.glb").c_str())->status, 409);
  // DELETE removes it (and a running one is canceled first).
  auto r2 = upload(c, hand(), "?format=off&name=other.off");
  std::string id2 = body_json(r2)["id"];
  wait_job(c, id2, [](const json& j) { return j["state"] == "running"; });
  EXPECT_EQ(c.Delete(("/api/v1/jobs/" + id2).c_str())->status, 204);
  EXPECT_EQ(c.Get(("/api/v1/jobs/" + id2).c_str())->status, 404);
  EXPECT_EQ(c.Delete(("/api/v1/jobs/" + id2).c_str())->status, 404);
  // The worker is free again quickly (polled for at most 5 s: the machine may be loaded).
  std::string m;
  for (auto until = Clock::now() + std::chrono::seconds(5); Clock::now() < until;) {
    m = c.Get("/metrics")->body;
    if (m.find("meshrig_workers_busy 0") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_NE(m.find("meshrig_workers_busy 0"), std::string::npos) << m;
}

TEST(Service, KillDashNineThenRestartCompletesTheJob) {
  TempDir tmp;
  fs::path data = tmp.path() / "data";
  std::string id;
  {
    Server s(data, {"--job-delay-ms", "10000"});
    auto c = s.client();
    auto r = upload(c, hand());
    ASSERT_EQ(r->status, 202);
    id = body_json(r)["id"];
    wait_job(c, id, [](const json& j) { return j["state"] == "running"; });
    EXPECT_EQ(s.stop(SIGKILL), -SIGKILL);
  }
  Server s2(data);
  auto c = s2.client();
  json j = wait_job(c, id, terminal);
  EXPECT_TRUE(terminal(j)) << j.dump();
  EXPECT_EQ(j["attempts"], 2);
  EXPECT_EQ(j["state"], "succeeded") << j.dump();
  EXPECT_EQ(c.Get(("/api/v1/jobs/" + id + "/mesh").c_str())->body, hand());
}

TEST(Service, SigtermExitsZeroAndRequeuesTheRunningJob) {
  TempDir tmp;
  fs::path data = tmp.path() / "data";
  std::string id;
  {
    Server s(data, {"--job-delay-ms", "15000", "--shutdown-grace", "1"});
    auto c = s.client();
    id = body_json(upload(c, hand()))["id"];
    wait_job(c, id, [](const json& j) { return j["state"] == "running"; });
    auto t0 = Clock::now();
    EXPECT_EQ(s.stop(SIGTERM), 0);
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
    EXPECT_NE(s.log().find("state=queued reason=shutdown"), std::string::npos) << s.log();
  }
  Server s2(data);
  auto c = s2.client();
  json j = wait_job(c, id, terminal);
  EXPECT_TRUE(terminal(j)) << j.dump();
}

TEST(Service, DuringShutdownNewJobsGet503) {
  TempDir tmp;
  Server s(tmp.path() / "data", {"--job-delay-ms", "6000", "--shutdown-grace", "20"});
  auto c = s.client();
  std::string id = body_json(upload(c, hand()))["id"];
  // In a worker's hands (its first stage reported), not only claimed: shutdown waits for it.
  wait_job(c, id, [](const json& j) { return j["state"] == "running" && j.value("stage", "") == "waiting"; });
  std::atomic<int> code{0};
  std::thread t([&] { code = s.stop(SIGTERM); });
  // Once the server has taken the signal (bounded wait: no fixed sleep to race with).
  auto until = Clock::now() + std::chrono::seconds(5);
  int ready = 0;
  while (Clock::now() < until) {
    auto h = c.Get("/readyz");
    ready = h ? h->status : -1;
    if (ready != 200) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(ready, 503);
  auto r = upload(c, hand(), "?format=off&name=late.off");
  EXPECT_TRUE(r) << "no answer during shutdown";
  if (r) {
    EXPECT_EQ(r->status, 503);
    EXPECT_EQ(error_code(r), "not_ready");
  }
  t.join();
  EXPECT_EQ(code.load(), 0);  // the running job finished within the grace period
}

TEST(Service, TwentyConcurrentUploadsAllComplete) {
  TempDir tmp;
  Server s(tmp.path() / "data");
  std::string mesh = hand();
  std::vector<std::string> ids(20), errors(20);
  std::vector<std::thread> threads;
  for (int i = 0; i < 20; ++i)
    threads.emplace_back([&, i] {
      auto c = s.client();
      auto r = upload(c, mesh, "?format=off&name=hand" + std::to_string(i) + ".off");
      // Debian's compiled cpp-httplib listens with a backlog of 5: under a burst of 20
      // connects on a loaded machine a connection can drop before any answer. Retry those
      // (transport errors only, never an HTTP status) once.
      if (!r) r = upload(c, mesh, "?format=off&name=hand" + std::to_string(i) + ".off");
      if (r && r->status == 202) ids[i] = body_json(r)["id"];
      else errors[i] = r ? std::to_string(r->status) + " " + r->body : httplib::to_string(r.error());
    });
  for (auto& t : threads) t.join();
  auto c = s.client();
  for (int i = 0; i < 20; ++i) {
    const std::string& id = ids[i];
    ASSERT_EQ(id.size(), 32u) << errors[i] << "\n" << s.log();
    json j = wait_job(c, id, terminal, 120);
    ASSERT_TRUE(terminal(j)) << j.dump();
    EXPECT_EQ(j["state"], "succeeded") << j.dump();
  }
  std::set<std::string> unique(ids.begin(), ids.end());
  EXPECT_EQ(unique.size(), 20u);
}

TEST(Service, ApiKeyGuardsApiButNotHealth) {
  TempDir tmp;
  Server s(tmp.path() / "data", {"--api-key", "s3cret-key"});
  auto c = s.client();
  EXPECT_EQ(c.Get("/healthz")->status, 200);
  auto no = c.Get("/api/v1/jobs");
  EXPECT_EQ(no->status, 401);
  EXPECT_EQ(error_code(no), "unauthorized");
  EXPECT_EQ(c.Get("/api/v1/jobs", {{"Authorization", "Bearer wrong"}})->status, 401);
  EXPECT_EQ(upload(c, hand())->status, 401);
  EXPECT_EQ(c.Get("/api/v1/jobs", {{"Authorization", "Bearer s3cret-key"}})->status, 200);
  EXPECT_EQ(upload(c, hand(), "?format=off", {{"Authorization", "Bearer s3cret-key"}})->status, 202);
  EXPECT_EQ(s.stop(SIGINT), 0);
  EXPECT_EQ(s.log().find("s3cret-key"), std::string::npos);  // the key is never logged
}

TEST(Service, StaticFilesCorsAndJsonLogs) {
  TempDir tmp;
  fs::path web = tmp.path() / "web";
  fs::create_directories(web / "assets");
  meshrig::test::write_file(web / "index.html", "<!doctype html><title>meshrig</title>");
  meshrig::test::write_file(web / "assets" / "app.js", "console.log(1)");
  meshrig::test::write_file(tmp.path() / "secret.txt", "no");
  Server s(tmp.path() / "data",
           {"--web-root", web.string(), "--cors-origin", "http://localhost:5173", "--log-format", "json"});
  auto c = s.client();
  auto i = c.Get("/");
  ASSERT_EQ(i->status, 200);
  EXPECT_NE(i->body.find("meshrig"), std::string::npos);
  EXPECT_EQ(i->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(c.Get("/assets/app.js")->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(c.Get("/../secret.txt")->status, 404);
  EXPECT_EQ(c.Get("/assets/%2e%2e/%2e%2e/secret.txt")->status, 404);
  EXPECT_EQ(c.Get("/api/v1/jobs")->get_header_value("Access-Control-Allow-Origin"), "http://localhost:5173");
  auto pre = c.Options("/api/v1/jobs");
  EXPECT_EQ(pre->status, 204);
  EXPECT_NE(pre->get_header_value("Access-Control-Allow-Headers").find("Authorization"), std::string::npos);
  // Every log line is one JSON object; requests carry method, path, status, ms.
  std::string log = s.log();
  bool saw_request = false;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    json j = json::parse(line, nullptr, false);
    ASSERT_TRUE(j.is_object()) << line;
    if (j.value("event", "") == "request") {
      saw_request = true;
      EXPECT_TRUE(j.contains("method") && j.contains("path") && j.contains("status") && j.contains("ms"));
    }
  }
  EXPECT_TRUE(saw_request);
}

TEST(Service, OpenApiDescribesEveryEndpoint) {
  std::string spec = read_file(meshrig::test::source_dir() / "api" / "openapi.yaml");
  EXPECT_EQ(spec.rfind("openapi: 3.1", 0), 0u);
  for (const char* path : {"/api/v1/jobs:", "/api/v1/jobs/{id}:", "/api/v1/jobs/{id}/events:", "/api/v1/jobs/{id}/cancel:",
                           "/api/v1/jobs/{id}/skeleton.json:", "/api/v1/jobs/{id}/rig.dae:", "/api/v1/jobs/{id}/rig.glb:",
                           "/api/v1/jobs/{id}/mesh:", "/api/v1/jobs/{id}/skeleton:", "/healthz:", "/readyz:", "/metrics:"})
    EXPECT_NE(spec.find(std::string("  ") + path + "\n"), std::string::npos) << path;
  for (const char* status : {"'400'", "'401'", "'404'", "'409'", "'413'", "'415'", "'422'", "'429'", "'503'"})
    EXPECT_NE(spec.find(status), std::string::npos) << status;
  // The schema check proper, where the validator is installed (pip openapi-spec-validator).
  auto probe = meshrig::test::run("python3 -c 'import openapi_spec_validator' 2>/dev/null");
  if (probe.exit_code != 0) return;
  auto v = meshrig::test::run(
      "python3 -c 'import sys; from openapi_spec_validator import validate; "
      "from openapi_spec_validator.readers import read_from_filename; "
      "validate(read_from_filename(sys.argv[1])[0])' " +
      meshrig::test::sh_quote((meshrig::test::source_dir() / "api" / "openapi.yaml").string()));
  EXPECT_EQ(v.exit_code, 0) << v.err;
}

TEST(Service, JobTimeoutFailsTheJobWithinASecond) {
  TempDir tmp;
  Server s(tmp.path() / "data", {"--job-timeout", "1", "--job-delay-ms", "30000"});
  auto c = s.client();
  std::string id = body_json(upload(c, hand()))["id"];
  json running = wait_job(c, id, [](const json& j) { return j["state"] == "running"; });
  ASSERT_EQ(running["state"], "running");
  auto t0 = Clock::now();
  json j = wait_job(c, id, terminal, 10);
  double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(j["state"], "failed");
  EXPECT_EQ(j["error"]["code"], "timeout") << j.dump();
  EXPECT_LT(secs, 2.0);  // the 1 s limit plus under a second to stop
  EXPECT_EQ(c.Get(("/api/v1/jobs/" + id + "/rig.dae").c_str())->status, 504);
}
