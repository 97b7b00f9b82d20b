// hdm batch: many trials through the library's analysis on worker threads, with the results catalog
// (SQLite in OUT, or PostgreSQL), resumable after a kill; --slurm writes (and --submit submits) a
// Slurm job array whose tasks are the batch's shards (docs/batch.md).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/progress.h"
#include "hdm/batch/batch.h"
#include "hdm/batch/catalog.h"
#include "hdm/batch/slurm.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"

namespace fs = std::filesystem;

namespace hdm::cli {
namespace {

struct BatchCommand {
  std::string input;
  std::string out;
  std::string catalog;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string shard;
  bool resume = false;
  double timeout_s = 0.0;
  std::string support = "distributed";
  ParamOptions params;
  std::string model;
  bool accept_poor = false;
  bool json = false;
  bool no_progress = false;
  bool status = false;
  // --slurm
  bool slurm = false;
  std::string partition;
  int array = 4;
  std::string time = "02:00:00";
  bool submit = false;
};

std::string clock_text(double s) {
  const long t = std::lround(std::max(0.0, s));
  return t >= 3600 ? fmt::format("{}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60) : fmt::format("{}:{:02d}", t / 60, t % 60);
}

// The bar on a terminal; one line per finished trial elsewhere (a log, a Slurm task's output).
class BatchBar {
 public:
  explicit BatchBar(bool enabled) : enabled_(enabled), bar_(enabled && progress_wanted()) {}
  void operator()(const BatchProgress& p) {
    if (!enabled_) return;
    const int finished = p.done + p.failed;
    const int todo = p.total - p.skipped;
    if (bar_) {
      const int width = 30;
      const int filled = todo > 0 ? static_cast<int>(30.0 * finished / todo + 0.5) : width;
      std::string bar(static_cast<std::size_t>(std::clamp(filled, 0, width)), '#');
      bar.resize(width, '.');
      std::fprintf(stderr, "\rbatch [%s] %d/%d  %d failed  %d running  %.2f trials/s  ETA %s  %s\x1b[K", bar.c_str(), finished, todo,
                   p.failed, p.running, p.rate_per_s, clock_text(p.eta_s).c_str(), p.last.c_str());
      std::fflush(stderr);
      open_ = true;
    } else if (finished > last_finished_) {
      std::fprintf(stderr, "batch: %d/%d %s (%d failed, %.2f trials/s, ETA %s)\n", finished, todo, p.last.c_str(), p.failed, p.rate_per_s,
                   clock_text(p.eta_s).c_str());
    }
    last_finished_ = finished;
  }
  void done() {
    if (open_) std::fputs("\n", stderr);
    open_ = false;
  }

 private:
  bool enabled_;
  bool bar_;
  bool open_ = false;
  int last_finished_ = 0;
};

// Runs `command`, returning its stdout; throws hdm::Error with its output when it fails.
std::string run_capture(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) fail("cannot run {}", command);
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int rc = pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  if (rc != 0) fail("{} failed: {}", command, out.empty() ? "no output" : out);
  return out;
}

void run_slurm(const BatchCommand& o) {
  if (o.input.empty()) fail("hdm batch --slurm needs the manifest or folder");
  if (!o.catalog.empty() && !is_postgres_url(o.catalog))
    fail("--slurm with --catalog {}: the tasks of an array share a PostgreSQL catalog (postgresql://…), or leave --catalog out for "
         "per-shard SQLite files merged by a job after the array",
         o.catalog);
  (void)read_batch_input(o.input);  // a bad manifest fails now, not in every task
  SlurmOptions so;
  const fs::path exe = executable_path();
  so.hdm = exe.empty() ? std::string("hdm") : exe.string();
  so.input = fs::absolute(o.input).lexically_normal().string();
  so.out = fs::absolute(o.out).lexically_normal().string();
  so.catalog = o.catalog;
  so.partition = o.partition;
  so.array = o.array;
  so.time = o.time;
  so.cpus_per_task = o.jobs;
  if (!o.params.file.empty()) so.batch_args.insert(so.batch_args.end(), {"--params", fs::absolute(o.params.file).string()});
  for (const std::string& s : o.params.overrides) so.batch_args.insert(so.batch_args.end(), {"--set", s});
  if (!o.model.empty()) so.batch_args.insert(so.batch_args.end(), {"--model", fs::absolute(o.model).string()});
  if (o.support != "distributed") so.batch_args.insert(so.batch_args.end(), {"--support", o.support});
  if (o.timeout_s > 0) so.batch_args.insert(so.batch_args.end(), {"--timeout-s", fmt::format("{}", o.timeout_s)});
  if (o.resume) so.batch_args.emplace_back("--resume");
  if (o.accept_poor) so.batch_args.emplace_back("--accept-poor");
  const SlurmScripts s = slurm_scripts(so);
  const fs::path dir = fs::path(so.out) / "slurm";
  fs::create_directories(dir);
  const std::string array_path = (dir / "hdm-batch.sbatch").string();
  write_text_file(array_path, s.array_script);
  fs::permissions(array_path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  std::string merge_path;
  if (!s.merge_script.empty()) {
    merge_path = (dir / "hdm-merge.sbatch").string();
    write_text_file(merge_path, s.merge_script);
    fs::permissions(merge_path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  }
  nlohmann::json j = {{"array_script", array_path}, {"merge_script", merge_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(merge_path)}};
  if (!o.submit) {
    if (o.json) {
      print_json(j);
      return;
    }
    fmt::print("wrote {} ({} tasks){}\n", array_path, o.array, merge_path.empty() ? "" : fmt::format(" and {}", merge_path));
    fmt::print("submit with: sbatch {}{}\n", array_path,
               merge_path.empty() ? "" : fmt::format(", then sbatch --dependency=afterany:JOBID {}", merge_path));
    return;
  }
  const std::string job = run_capture("sbatch --parsable " + shell_quote(array_path));
  const std::string job_id = job.substr(0, job.find(';'));
  j["job_id"] = job_id;
  std::string merge_id;
  if (!merge_path.empty()) {
    const std::string m = run_capture(fmt::format("sbatch --parsable --dependency=afterany:{} {}", job_id, shell_quote(merge_path)));
    merge_id = m.substr(0, m.find(';'));
    j["merge_job_id"] = merge_id;
  }
  if (o.json) {
    print_json(j);
    return;
  }
  fmt::print("{}\n", job_id);
  if (!merge_id.empty()) fmt::print(stderr, "hdm batch: array job {} ({} tasks), merge job {} after it\n", job_id, o.array, merge_id);
}

void run_status(const BatchCommand& o) {
  const std::string url = catalog_url_for(o.catalog.empty() ? o.out : o.catalog);
  Catalog catalog(url);
  const Catalog::Counts c = catalog.counts();
  if (o.json) {
    print_json({{"catalog", catalog.database().describe()},
                {"total", c.total()},
                {"pending", c.pending},
                {"running", c.running},
                {"done", c.done},
                {"failed", c.failed}});
    return;
  }
  fmt::print("{}: {} trials; {} done, {} failed, {} running, {} pending\n", catalog.database().describe(), c.total(), c.done, c.failed, c.running,
             c.pending);
  for (const auto& row :
       catalog.query("SELECT path, error FROM trials WHERE status = 'failed' ORDER BY id").rows)
    fmt::print("  failed: {}: {}\n", sql_text(row[0]), sql_text(row[1]));
}

void run(BatchCommand& o) {
  if (o.out.empty() && !(o.status && !o.catalog.empty())) fail("hdm batch needs -o OUT, the output folder (see hdm batch --help)");
  if (o.status) return run_status(o);
  if (o.slurm) return run_slurm(o);
  if (o.input.empty()) fail("hdm batch needs a manifest (CSV) or a folder of trials; see hdm batch --help");
  BatchOptions bo;
  bo.out = o.out;
  bo.catalog = o.catalog;
  bo.jobs = o.jobs;
  if (!o.shard.empty()) std::tie(bo.shard_index, bo.shard_count) = parse_shard(o.shard);
  bo.timeout_s = o.timeout_s;
  bo.retry_failed = !o.resume;
  bo.accept_poor = o.accept_poor;
  bo.params = load_params(o.params);
  bo.model_path = o.model;
  bo.support = o.support;
  bo.command_line = command_line();
  const BatchInput input = read_batch_input(o.input);
  BatchBar bar(!o.no_progress && !o.json);
  const BatchResult r = run_batch(input, bo, std::ref(bar));
  bar.done();
  const double per_trial = r.done + r.failed > 0 ? r.trial_seconds / (r.done + r.failed) : 0.0;
  const double catalog_share = r.trial_seconds > 0 ? 100.0 * r.catalog_seconds / r.trial_seconds : 0.0;
  if (o.json) {
    nlohmann::json failures = nlohmann::json::array();
    for (const BatchTrialOutcome& t : r.outcomes)
      if (t.status == "failed") failures.push_back({{"path", t.path}, {"error", t.error}});
    print_json({{"catalog", r.catalog},
                {"shard", r.shard},
                {"trials", r.total},
                {"skipped", r.skipped},
                {"done", r.done},
                {"failed", r.failed},
                {"recovered", r.recovered},
                {"wall_s", r.wall_s},
                {"trials_per_s", r.trials_per_s()},
                {"trial_seconds_mean", per_trial},
                {"catalog_seconds", r.catalog_seconds},
                {"catalog_percent_of_trial_time", catalog_share},
                {"peak_rss_mb", r.peak_rss_kb / 1024.0},
                {"jobs", o.jobs},
                {"failures", failures}});
    return;
  }
  fmt::print("hdm batch: {} trials{}: {} done now, {} failed, {} skipped (done before){}\n", r.total,
             r.shard.empty() ? "" : fmt::format(" in shard {}", r.shard), r.done, r.failed, r.skipped,
             r.recovered ? fmt::format(", {} left running by a killed run taken again", r.recovered) : "");
  if (r.done + r.failed > 0)
    fmt::print("  {:.1f} s wall on {} worker{}: {:.3f} trials/s, {:.2f} s per trial; catalog writes {:.1f} ms per trial ({:.2f}% of the trial time); "
               "peak memory {:.0f} MB\n",
               r.wall_s, o.jobs, o.jobs == 1 ? "" : "s", r.trials_per_s(), per_trial, 1000.0 * r.catalog_seconds / (r.done + r.failed),
               catalog_share, r.peak_rss_kb / 1024.0);
  for (const BatchTrialOutcome& t : r.outcomes)
    if (t.status == "failed") fmt::print("  failed: {}: {}\n", t.path, t.error);
  fmt::print("  catalog: {}  (hdm catalog summary {}; hdm catalog query {} \"SQL\")\n", r.catalog, o.out, o.out);
}

}  // namespace

void register_batch_command(CLI::App& app) {
  auto o = std::make_shared<BatchCommand>();
  auto* cmd = app.add_subcommand(
      "batch",
      "analyse many trials (a manifest CSV or a folder) on worker threads into OUT/trials/<name>/, with a results catalog (SQLite "
      "OUT/catalog.sqlite, or PostgreSQL); rerun the same command after a kill and only the unfinished trials run; docs/batch.md");
  cmd->add_option("INPUT", o->input,
                  "a manifest CSV (header path,subject,mass_kg,static,markerset,support,options; relative paths from its folder) or a "
                  "folder scanned for .c3d/.trc (static trials named *static*/*calib*; subjects.csv beside them)");
  cmd->add_option("-o,--out", o->out, "output folder: trials/<name>/ per trial (hdm analyze's files), catalog.sqlite (required but with --status --catalog)");
  cmd->add_option("--jobs", o->jobs, "worker threads, one analysis each (default: the cores)")->check(CLI::Range(1, 1024))->capture_default_str();
  cmd->add_option("--catalog", o->catalog, "the catalog: a file (default OUT/catalog.sqlite) or postgresql://USER@HOST:PORT/DB for many machines");
  cmd->add_option("--shard", o->shard, "i/K: only the trials whose index in the input mod K is i (0 <= i < K), as Slurm array task i of K");
  cmd->add_flag("--resume", o->resume,
                "go on with the batch in OUT, running only what is unfinished (failed trials keep their failure; without it they are "
                "tried again). Trials done with the same input, options and version are always skipped");
  cmd->add_option("--timeout-s", o->timeout_s, "per-trial time limit (s; checked between frames of each stage; 0 = none); a trial over it fails")
      ->check(CLI::NonNegativeNumber);
  add_support_option(cmd, o->support);
  add_param_options(cmd, o->params);
  cmd->add_option("--model", o->model, "one subject model for every trial (no calibration); default: calibrate each trial")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--accept-poor", o->accept_poor,
                "keep a trial's result that fails the quality gate, marked as poor in its summary (without it such a trial is recorded "
                "as failed with the gate's checks, and nothing is written for it)");
  cmd->footer(
      "Exit codes: 0 the batch ran, whatever its trials did (a trial's failure is in the catalog: hdm batch --status, hdm catalog "
      "summary); 1 bad input or settings (a manifest's file and line, an unreachable catalog, a bad --shard); 2 internal error.");
  cmd->add_flag("--json", o->json, "print the batch's figures as JSON");
  cmd->add_flag("--no-progress", o->no_progress, "no progress bar or per-trial lines on stderr");
  cmd->add_flag("--status", o->status, "print the catalog's counts and failures (of OUT, or --catalog) and exit");
  auto* slurm = cmd->add_flag("--slurm", o->slurm,
                              "write an sbatch job-array script into OUT/slurm/ (task i runs --shard i/K against --catalog, or per-shard "
                              "SQLite files that a dependent job merges) instead of running");
  cmd->add_option("--partition", o->partition, "--slurm: the partition (default: the cluster's)")->needs(slurm);
  cmd->add_option("--array", o->array, "--slurm: K, the number of array tasks (shards)")->check(CLI::Range(1, 100000))->capture_default_str()->needs(slurm);
  cmd->add_option("--time", o->time, "--slurm: each task's time limit ([D-]HH:MM:SS)")->capture_default_str()->needs(slurm);
  cmd->add_flag("--submit", o->submit, "--slurm: submit the script with sbatch and print the job id")->needs(slurm);
  cmd->callback([o] { run(*o); });
}

}  // namespace hdm::cli
