// A rigging job as the API and the store see it: plain data, no behaviour.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace meshrig::api {

enum class JobState { queued, running, succeeded, failed, canceled };
enum class JobKind { rig, reskin };

const char* to_string(JobState s);
const char* to_string(JobKind k);
bool parse_job_state(const std::string& s, JobState* out);
bool is_terminal(JobState s);

// The result files a job can produce, in this order.
inline const std::vector<std::string>& all_outputs() {
  static const std::vector<std::string> v{"skeleton.json", "rig.dae", "rig.glb"};
  return v;
}

// What the client may choose per job. Normalized (sorted outputs) before hashing.
struct JobOptions {
  int max_influences = 4;   // joints per vertex, 1..8
  double detail = 0.5;      // 0..1
  int max_joints = 0;       // 0: no cap
  std::string up_axis = "y";  // "y" or "z" (COLLADA up axis)
  // 0: an open mesh fails with open_mesh; else holes of at most this many boundary edges
  // are filled before the extraction (3..1000; ReadOptions::fill_holes).
  int fill_holes = 0;
  std::string extraction = "stable";  // "stable" or "qem" (set_extraction, core/pipeline.h)
  std::vector<std::string> outputs = all_outputs();  // subset of all_outputs(), in that order
};

struct Job {
  std::string id;            // 32 hex characters (128 random bits)
  JobKind kind = JobKind::rig;
  std::string name;          // display name ("elephant.off"); never used as a path
  std::string format;        // "obj"|"off"|"ply"|"stl", or "" to sniff
  JobOptions options;
  JobState state = JobState::queued;
  std::string stage;         // current or last stage
  double progress = 0;       // 0..1
  std::int64_t created_ms = 0, started_ms = 0, finished_ms = 0;  // Unix ms; 0 = not yet
  std::vector<std::pair<std::string, double>> stage_seconds;
  std::string error_code, error_message;  // set when failed/canceled
  std::string mesh_blob;     // sha256 of the upload
  std::int64_t mesh_bytes = 0;
  std::string skeleton_blob; // reskin jobs: sha256 of the edited skeleton JSON
  std::string parent_id;     // reskin jobs: the job whose mesh is reused
  std::string cache_key;     // sha256 over inputs and normalized options
  bool cached = false;       // answered from a stored result
  // Hole filling (options.fill_holes): holes and boundary edges closed; -1: it did not run.
  int holes_filled = -1, hole_edges_filled = 0;
  int attempts = 0;          // times a worker started it
  std::map<std::string, std::string> results;  // output name -> blob sha256
};

}  // namespace meshrig::api
