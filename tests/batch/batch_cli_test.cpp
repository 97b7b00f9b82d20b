// hdm batch and hdm catalog from the command line, on synthetic walks: a bad file isolated, the figures
// equal a single hdm analyze, a rerun skips what is done, bad options and time limits are the trial's
// failure; and kill -9 at random moments, then the same command again, loses nothing and redoes only
// what was unfinished.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "hdm/batch/catalog.h"
#include "hdm/core/file_util.h"
#include "hdm/core/manifest.h"
#include "support/process.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace hdm {
namespace {

// Synthetic walks (one stride each, seeded noise) once per test binary, and a corrupt C3D.
const std::string& trial_folder() {
  static const std::string dir = [] {
    const std::string d = test::temp_dir("batch_cli_trials");
    for (int seed = 1; seed <= 8; ++seed) {
      const auto r = test::run_hdm(fmt::format("synth --motion walk --strides 1 --noise-mm 1 --seed {} -o {}/walk{}.c3d", seed, d, seed));
      EXPECT_EQ(r.status, 0) << r.out;
      fs::remove(fmt::format("{}/walk{}_true.csv", d, seed));
      fs::remove(fmt::format("{}/walk{}_true.mot", d, seed));
    }
    test::write_file(d + "/broken.c3d", read_text_file(d + "/walk1.c3d").substr(0, 600));
    return d;
  }();
  return dir;
}

nlohmann::json json_of(const test::CliRun& r) {
  const std::size_t at = r.out.find('{');
  return nlohmann::json::parse(r.out.substr(at == std::string::npos ? 0 : at));
}

TEST(BatchCli, IsolatesAFailureMatchesAnalyzeAndSkipsWhatIsDone) {
  const std::string dir = test::temp_dir("batch_cli");
  test::write_file(dir + "/m.csv", fmt::format("path,subject,mass_kg,static,markerset,support,options\n"
                                               "{0}/walk1.c3d,s1,70,,,,\n{0}/walk2.c3d,s2,,,,,\n{0}/broken.c3d,s1,,,,,\n"
                                               "{0}/walk3.c3d,s2,,,,,bogus.key=1\n",
                                               trial_folder()));
  const std::string out = dir + "/out";
  auto r = test::run_hdm(fmt::format("batch {}/m.csv -o {} --jobs 2 --json --no-progress", dir, out), false);
  ASSERT_EQ(r.status, 0) << r.out;
  nlohmann::json j = json_of(r);
  EXPECT_EQ(j["done"], 2);
  EXPECT_EQ(j["failed"], 2);
  EXPECT_LT(j["catalog_percent_of_trial_time"].get<double>(), 5.0) << "the catalog's cost per trial";
  Catalog c(out + "/catalog.sqlite");
  const SqlResult failed = c.query("SELECT path, error FROM trials WHERE status = 'failed' ORDER BY path");
  ASSERT_EQ(failed.rows.size(), 2u);
  EXPECT_NE(sql_text(failed.rows[0][1]).find("broken.c3d"), std::string::npos) << sql_text(failed.rows[0][1]);
  EXPECT_NE(sql_text(failed.rows[1][1]).find("m.csv line 5"), std::string::npos) << sql_text(failed.rows[1][1]);
  EXPECT_NE(sql_text(failed.rows[1][1]).find("bogus.key"), std::string::npos) << sql_text(failed.rows[1][1]);
  // The figures of hdm analyze on the same trial with the same mass.
  r = test::run_hdm(fmt::format("analyze {}/walk1.c3d --mass 70 -o {}/single --json", trial_folder(), dir), false);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json single = json_of(r);
  const SqlResult row = c.query(
      "SELECT r.marker_rms_m, r.mean_vertical_grf_over_weight, r.total_positive_work_j, r.total_negative_work_j, r.residual_torque_rms_nm, "
      "r.mass_kg, r.summary_json FROM results r JOIN trials t ON t.id = r.trial_id WHERE t.path LIKE '%walk1.c3d'");
  ASSERT_EQ(row.rows.size(), 1u);
  const char* keys[] = {"marker_rms_m", "mean_vertical_grf_over_weight", "total_positive_work_j", "total_negative_work_j",
                        "residual_torque_rms_nm", "mass_kg"};
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(sql_number(row.rows[0][k]), single[keys[k]].get<double>()) << keys[k];
  EXPECT_EQ(nlohmann::json::parse(sql_text(row.rows[0][6]))["work_by_joint"], single["work_by_joint"]);
  EXPECT_TRUE(verify_manifest(out + "/trials/" + fs::path(trial_folder()).filename().string() + "/walk1").ok()) << "each trial's folder is hdm analyze's, whole";
  // Again: the done trials are skipped; the failures are tried again (and fail again).
  r = test::run_hdm(fmt::format("batch {}/m.csv -o {} --json --no-progress", dir, out), false);
  j = json_of(r);
  EXPECT_EQ(j["skipped"], 2);
  EXPECT_EQ(j["done"], 0);
  EXPECT_EQ(j["failed"], 2);
  // --resume leaves them.
  r = test::run_hdm(fmt::format("batch {}/m.csv -o {} --json --no-progress --resume", dir, out), false);
  j = json_of(r);
  EXPECT_EQ(j["done"].get<int>() + j["failed"].get<int>(), 0);
  // Changed parameters: every trial is run again.
  r = test::run_hdm(fmt::format("batch {}/m.csv -o {} --json --no-progress --set contact.friction=0.9", dir, out), false);
  j = json_of(r);
  EXPECT_EQ(j["skipped"], 0);
  EXPECT_EQ(j["done"], 2);
  // The catalog verbs.
  r = test::run_hdm(fmt::format("catalog query {} \"SELECT COUNT(*) AS n FROM trials WHERE status = 'done'\" --csv", out), false);
  EXPECT_EQ(r.out, "n\n2\n");
  r = test::run_hdm(fmt::format("catalog summary {} --json", out), false);
  EXPECT_EQ(json_of(r)["trials"]["failed"], 2);
  r = test::run_hdm(fmt::format("batch --status -o {} --json", out), false);
  EXPECT_EQ(json_of(r)["done"], 2);
  r = test::run_hdm(fmt::format("catalog query {} \"SELECT nonsense FROM trials\"", out));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no such column"), std::string::npos) << r.out;
}

TEST(BatchCli, ATrialOverItsTimeLimitFailsAndTheBatchGoesOn) {
  const std::string dir = test::temp_dir("batch_timeout");
  test::write_file(dir + "/m.csv", fmt::format("path\n{0}/walk1.c3d\n{0}/walk2.c3d\n", trial_folder()));
  const auto r = test::run_hdm(fmt::format("batch {}/m.csv -o {}/out --jobs 1 --timeout-s 0.05 --json --no-progress", dir, dir), false);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = json_of(r);
  EXPECT_EQ(j["failed"], 2);
  EXPECT_NE(j["failures"][0]["error"].get<std::string>().find("timed out"), std::string::npos) << j.dump();
  EXPECT_FALSE(fs::exists(dir + "/out/trials/" + fs::path(trial_folder()).filename().string() + "/walk1")) << "a trial that timed out writes nothing";
}

TEST(BatchCli, BadBatchesAreRefusedWithTheReason) {
  const std::string dir = test::temp_dir("batch_bad");
  auto r = test::run_hdm(fmt::format("batch {}/none.csv -o {}/out", dir, dir));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no manifest or folder"), std::string::npos) << r.out;
  test::write_file(dir + "/m.csv", "path\n" + trial_folder() + "/walk1.c3d\n");
  r = test::run_hdm(fmt::format("batch {}/m.csv -o {}/out --shard 4/4", dir, dir));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("0 <= i < K"), std::string::npos) << r.out;
  r = test::run_hdm(fmt::format("batch {}/m.csv -o {}/out --catalog postgresql://nobody@127.0.0.1:1/x?connect_timeout=2", dir, dir));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("cannot connect to the PostgreSQL catalog"), std::string::npos) << r.out;
  r = test::run_hdm(fmt::format("batch {}/m.csv -o {}/out --slurm --catalog {}/c.sqlite", dir, dir, dir));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("share a PostgreSQL catalog"), std::string::npos) << r.out;
  r = test::run_hdm(fmt::format("batch {}/m.csv -o {}/out --slurm --array 3 --partition debug", dir, dir));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(read_text_file(dir + "/out/slurm/hdm-batch.sbatch").find("--array=0-2"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/out/slurm/hdm-merge.sbatch"));
}

using test::spawn_hdm;
using test::wait_status;

// path -> (status, finished_utc) of every trial.
std::map<std::string, std::pair<std::string, std::string>> trial_states(const std::string& db) {
  std::map<std::string, std::pair<std::string, std::string>> s;
  if (!fs::exists(db)) return s;
  Catalog c(db);
  for (const auto& row : c.query("SELECT path, status, finished_utc FROM trials").rows) s[sql_text(row[0])] = {sql_text(row[1]), sql_text(row[2])};
  return s;
}

TEST(BatchCliSlow, KillNineAnywhereThenTheSameCommandLosesNothingAndRedoesOnlyTheUnfinished) {
  const std::string dir = test::temp_dir("batch_kill");
  std::string manifest = "path,subject\n";
  for (int k = 1; k <= 8; ++k) manifest += fmt::format("{}/walk{}.c3d,s{}\n", trial_folder(), k, k);
  manifest += trial_folder() + "/broken.c3d,bad\n";
  test::write_file(dir + "/m.csv", manifest);
  const std::string out = dir + "/out", db = out + "/catalog.sqlite";
  const std::vector<std::string> args = {"batch", dir + "/m.csv", "-o", out, "--jobs", "2", "--no-progress"};
  // A complete reference run, timed to place the kills.
  const std::string ref = dir + "/ref";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(wait_status(spawn_hdm({"batch", dir + "/m.csv", "-o", ref, "--jobs", "2", "--no-progress"})), 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(21);
  // Each try gets a small part of the batch done before it is killed, so that most tries are killed.
  std::uniform_real_distribution<double> at(0.0, 0.15 * seconds);
  int kills = 0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    const auto before = trial_states(db);
    const pid_t pid = spawn_hdm(args);
    std::this_thread::sleep_for(std::chrono::duration<double>(at(rng)));
    kill(pid, SIGKILL);
    const int status = wait_status(pid);
    kills += WIFSIGNALED(status);
    // What was done stays done, with its first finish: nothing done is redone.
    const auto now = trial_states(db);
    for (const auto& [path, state] : before)
      if (state.first == "done") {
        ASSERT_TRUE(now.count(path));
        EXPECT_EQ(now.at(path), state) << path << " was done before the kill and must not be run again";
      }
    // Every done trial's folder is whole.
    for (const auto& [path, state] : now)
      if (state.first == "done") {
        EXPECT_TRUE(verify_manifest(out + "/trials/" + fs::path(trial_folder()).filename().string() + "/" + fs::path(path).stem().string()).ok())
            << path;
      }
  }
  // The same command to the end.
  const auto before = trial_states(db);
  ASSERT_EQ(wait_status(spawn_hdm(args)), 0);
  const auto final_states = trial_states(db);
  ASSERT_EQ(final_states.size(), 9u);
  for (const auto& [path, state] : final_states) {
    EXPECT_EQ(state.first, fs::path(path).filename() == "broken.c3d" ? "failed" : "done") << path;
    if (before.count(path) && before.at(path).first == "done") {
      EXPECT_EQ(before.at(path), state) << path;
    }
  }
  // No staging folder is left, and the figures equal the uninterrupted run's.
  for (const auto& e : fs::recursive_directory_iterator(out + "/trials"))
    EXPECT_EQ(e.path().filename().string().find(".hdm-tmp-"), std::string::npos) << e.path();
  Catalog a(db), b(ref + "/catalog.sqlite");
  const std::string q =
      "SELECT t.path, r.total_positive_work_j, r.marker_rms_m, r.mean_vertical_grf_over_weight FROM trials t JOIN results r ON r.trial_id = t.id "
      "ORDER BY t.path";
  const SqlResult ra = a.query(q), rb = b.query(q);
  ASSERT_EQ(ra.rows.size(), 8u);
  ASSERT_EQ(rb.rows.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i)
    for (std::size_t k = 1; k < 4; ++k) EXPECT_DOUBLE_EQ(sql_number(ra.rows[i][k]), sql_number(rb.rows[i][k])) << sql_text(ra.rows[i][0]);
  EXPECT_GE(kills, 4) << "too few tries were killed to test anything";
  std::cout << "kill -9 of hdm batch (a " << seconds << " s batch of 9 trials): " << kills << " of 12 runs killed; the rerun finished the rest\n";
}

}  // namespace
}  // namespace hdm
