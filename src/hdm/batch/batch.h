#pragma once
// `hdm batch`: many trials through the library's analysis on worker threads, one world each, with
// the results catalog (catalog.h) recording what ran, with which version and parameters, and what
// failed (docs/batch.md). Each trial's folder is written whole or not at all (core/output_folder.h);
// a trial that fails is recorded with its error and the batch goes on; a batch killed anywhere and
// run again redoes only what was unfinished.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hdm/sim/params.h"

namespace hdm {

// One trial to analyse: a manifest row (header path,subject,mass_kg,static,markerset,support,options)
// or a file found in a scanned folder. Paths are absolute.
struct BatchTrial {
  std::string path;
  std::string subject;
  std::optional<double> mass_kg;
  std::string static_path;
  std::string markerset;  // a built-in set's name or a marker-set file; "" = chosen from the labels
  std::string support;    // "" = the batch's (--support)
  std::string options;    // space-separated KEY=VALUE: parameter keys as --set takes them, and filter_hz, up, markers,
                          // height_m, replay, accept_poor (docs/batch.md)
  std::string where;      // "manifest.csv line 4" or the folder, for messages
};

struct BatchInput {
  std::string source;    // the manifest or the folder, as given
  std::string base_dir;  // what the trials' output folders are named relative to
  std::vector<BatchTrial> trials;
};

// Reads a manifest CSV. Throws hdm::Error naming the file and line for a wrong header, a bad mass, a
// missing trial or static file (relative paths are relative to the manifest's folder).
BatchInput read_batch_manifest(const std::string& path);
// Finds the .c3d and .trc files under `dir` (recursively, sorted). The naming rule: a file whose name
// contains "static" or "calib" (any case) is a static trial, not analysed, and is the static trial of
// the other trials of its subject in its folder. The subject is the trial's folder name below `dir`,
// or, for files directly in `dir`, the name up to its first '_' or '-' (CMU's 02_01 → 02,
// subject01_walk1 → subject01). A `subjects.csv` in `dir` (header subject,mass_kg,static[,markerset])
// gives a subject's mass, static trial (relative to `dir`) and marker set, beating the rule.
BatchInput scan_batch_folder(const std::string& dir);
// A manifest file or a folder.
BatchInput read_batch_input(const std::string& manifest_or_dir);

struct BatchOptions {
  std::string out;                  // the output folder: OUT/trials/<name>/ per trial, OUT/catalog.sqlite
  std::string catalog;              // "" = OUT/catalog.sqlite; a file or a postgresql:// URL
  int jobs = 1;                     // worker threads
  int shard_index = 0;              // --shard i/K: this process takes the trials whose index mod K is i
  int shard_count = 1;
  double timeout_s = 0.0;           // per trial, checked at each progress step of the analysis; 0 = none
  bool retry_failed = true;         // run failed trials again when their inputs are unchanged
  bool accept_poor = false;         // write results that fail the quality gate, marked as poor (else: failed)
  Params params;                    // the batch's parameters (--params, --set); a trial's options add to them
  std::string model_path;           // a subject model for every trial (no calibration); "" = calibrate each
  std::string support = "distributed";
  std::string command_line;         // for the runs table and each folder's manifest
  double stale_after_s = 6 * 3600;  // a trial left running on another host longer than this is run again
};

struct BatchProgress {
  int total = 0;     // trials of this shard
  int skipped = 0;   // done before, unchanged
  int done = 0;      // done in this run
  int failed = 0;    // failed in this run
  int running = 0;
  double elapsed_s = 0.0;
  double rate_per_s = 0.0;  // trials finished per second in this run
  double eta_s = 0.0;
  std::string last;  // the last trial finished, with its status
};

struct BatchTrialOutcome {
  std::string path;
  std::string status;  // done | failed
  std::string error;
  double wall_s = 0.0;
};

struct BatchResult {
  std::string catalog;  // the catalog's description
  std::string shard;
  int total = 0, skipped = 0, done = 0, failed = 0, recovered = 0;
  double wall_s = 0.0;
  double trial_seconds = 0.0;    // the analyses' wall time, summed over trials
  double catalog_seconds = 0.0;  // the catalog's claims and writes, summed over trials
  long peak_rss_kb = 0;          // the process's peak resident memory
  std::vector<BatchTrialOutcome> outcomes;  // the trials run now, in the order they finished
  [[nodiscard]] double trials_per_s() const { return wall_s > 0 ? (done + failed) / wall_s : 0.0; }
};

// Registers this shard's trials in the catalog, then runs the pending ones on options.jobs threads.
// `progress` is called (from one thread at a time) whenever a trial starts or finishes. Throws
// hdm::Error for a problem of the batch itself (the catalog cannot be opened, OUT cannot be written,
// the manifest is bad); a trial's own failure is recorded, not thrown.
BatchResult run_batch(const BatchInput& input, const BatchOptions& options,
                      const std::function<void(const BatchProgress&)>& progress = {});

// The shard "i/K" parsed (0 <= i < K); throws hdm::Error otherwise.
std::pair<int, int> parse_shard(const std::string& text);

// This host's name (gethostname), as the catalog records it.
std::string host_name();

}  // namespace hdm
