#pragma once
// The results catalog of `hdm batch` (docs/batch.md): which trials ran, with which version and
// parameters, which failed and why, and each trial's summary.json figures as columns, in SQLite (one
// file, the default) or PostgreSQL (many machines at once). One schema for both, made and upgraded
// by numbered migrations (schema_migrations); a catalog newer than this hdm is refused.
//
// Tables:
//   runs         one row per `hdm batch` process: hdm_version, parameters (the TOML text),
//                params_sha256, host, pid, command, shard, jobs, start and end, counts;
//   trials       one row per input trial (unique by path): input_sha256 (the trial and its static
//                trial), input_bytes, subject, mass_kg, static_path, markerset, support, options, options_key (what
//                the result depends on), hdm_version, shard, status (pending, running, done, failed),
//                error, wall_s, output_dir, the run and worker that claimed it;
//   results      per done trial, the summary.json figures (marker_rms_m, mean_vertical_grf_over_weight,
//                residual_*_rms, total_*_work_j, total_positive_work_j_per_kg, the spatiotemporal means,
//                ...) and summary_json itself;
//   joint_work   per done trial and joint: positive_j, negative_j, net_j, absolute_j;
//   diagnostics  per trial, its warnings and notes (severity, code, message, frame).
//
// A trial is claimed by one worker: in PostgreSQL with SELECT … FOR UPDATE SKIP LOCKED, in SQLite
// under its one write lock (BEGIN IMMEDIATE). Every change is one transaction, so a killed process
// leaves the catalog as it was before that change.
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hdm/batch/sql_database.h"

namespace hdm {

// The schema version this hdm writes (the last migration).
int catalog_schema_version();

// What a trial's result depends on, as registered.
struct CatalogEntry {
  std::string path;          // absolute
  std::string input_sha256;  // of the trial file, then the static trial's (sha256 of both hashes)
  std::string subject;
  std::optional<double> mass_kg;
  std::string static_path;
  std::string markerset;
  std::string support;
  std::string options;
  std::string options_key;   // every setting the result depends on, hashed
  std::string hdm_version;
  std::string shard;         // "i/K", or "" when not sharded
  std::string output_dir;
  std::int64_t input_bytes = 0;  // the trial's and static trial's sizes: the larger are claimed first (the longest
                                 // first, so that no worker is left with a long trial at the end)
};

// A trial as the catalog holds it.
struct CatalogTrial {
  std::int64_t id = 0;
  CatalogEntry entry;
  std::string status;
  std::string error;
  double wall_s = 0.0;
};

struct CatalogRunInfo {
  std::string hdm_version;
  std::string parameters;  // the TOML text
  std::string params_sha256;
  std::string host;
  std::int64_t pid = 0;
  std::string command;
  std::string source;  // the manifest or folder
  std::string shard;
  int jobs = 1;
};

// Counts by status and what registering changed.
struct CatalogRegistration {
  int added = 0;        // new trials
  int kept_done = 0;    // done with the same input, options and version: skipped
  int reset = 0;        // done or failed before, but the input, options or version changed, or failed: run again
  int recovered = 0;    // left running by a process that is gone: run again
};

class Catalog {
 public:
  // Opens (and makes or upgrades) the catalog at `url` (sql_database.h). Throws hdm::Error naming it.
  explicit Catalog(const std::string& url);
  ~Catalog();
  Catalog(Catalog&&) noexcept;
  Catalog& operator=(Catalog&&) noexcept;

  [[nodiscard]] const std::string& url() const { return url_; }
  [[nodiscard]] SqlDatabase& database() { return *db_; }
  // The schema version the catalog holds.
  int schema_version();

  std::int64_t begin_run(const CatalogRunInfo& info);
  void end_run(std::int64_t run_id, int done, int failed, double wall_s);

  // Registers the trials of one shard (entries all with the same shard) in one transaction. A trial
  // done before with the same input_sha256, options_key and hdm_version stays done (a resumed batch
  // skips it); one that failed, changed, or was left running by a process on `host` that is no longer
  // alive (its claimed_by is host:pid), or by any process longer ago than `stale_after_s`, goes back to
  // pending. With `retry_failed` false, failed trials with unchanged inputs stay failed.
  CatalogRegistration register_trials(const std::vector<CatalogEntry>& entries, const std::string& host, double stale_after_s,
                                      bool retry_failed = true);

  // Claims the next pending trial of `shard` for `worker` ("host:pid:thread"), marking it running: the
  // largest input first, then in order of registration; none when no trial is pending.
  std::optional<CatalogTrial> claim(const std::string& shard, std::int64_t run_id, const std::string& worker);
  // A claimed trial finished: its status done, its figures from summary.json, in one transaction.
  void finish(std::int64_t trial_id, const nlohmann::json& summary, double wall_s);
  // A claimed trial failed: its status failed with `error` (the message a single hdm analyze would
  // print), and its diagnostics when it got that far.
  void fail_trial(std::int64_t trial_id, const std::string& error, double wall_s);
  // A claimed trial given back unrun: pending again.
  void release(std::int64_t trial_id);

  // Every trial of `shard` ("" for all), in id order.
  std::vector<CatalogTrial> trials(const std::optional<std::string>& shard = std::nullopt);
  // Counts of trials by status.
  struct Counts {
    int pending = 0, running = 0, done = 0, failed = 0;
    [[nodiscard]] int total() const { return pending + running + done + failed; }
  };
  Counts counts(const std::optional<std::string>& shard = std::nullopt);

  // A user's read-only SQL (any statement the engine runs; the CLI's catalog query).
  SqlResult query(const std::string& sql) { return db_->query(sql); }

 private:
  void migrate();
  std::string url_;
  std::unique_ptr<SqlDatabase> db_;
};

// `hdm catalog summary`: counts by status, failures grouped by error, and the distributions (n, mean,
// SD, min, median, max) of the main figures, as JSON and as text.
nlohmann::json catalog_summary(Catalog& catalog);
std::string catalog_summary_text(const nlohmann::json& summary);

// `hdm catalog merge A B … -o C`: the trials (with their results, joint work and diagnostics) and runs
// of SQLite catalogs into a new or existing SQLite catalog C. A trial in several (the same path) is
// taken from the catalog where it last finished. Returns the number of trials in C.
int merge_catalogs(const std::vector<std::string>& inputs, const std::string& output);

// The catalog a batch output folder holds: OUT/catalog.sqlite, or `url` itself when it names a
// PostgreSQL database or a file.
std::string catalog_url_for(const std::string& out_or_url);

// The rows as CSV (a header line, RFC 4180 quoting) and as a JSON list of row objects.
std::string sql_result_csv(const SqlResult& result);
nlohmann::json sql_result_json(const SqlResult& result);

}  // namespace hdm
