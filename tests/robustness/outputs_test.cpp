// Issue 16, the output side, end to end through the hdm executable: no output overwrites an input, a
// bad output path fails before any computing, a rerun leaves no stale file, a planted symlink is never
// written through, and a run killed at any moment leaves the previous result whole or the new one whole.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <thread>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/manifest.h"
#include "hdm/core/sha256.h"
#include "support/process.h"
#include "support/test_support.h"

namespace hdm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// stdout and stderr together: the error messages are on stderr.
test::CliRun run(const std::string& args) {
  return test::run_hdm(args, true);
}

int staging_folders(const std::string& dir, const std::string& name) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind(name + ".hdm-tmp-", 0) == 0;
  return n;
}

// A short synthetic walk at a low rate and the default model as a file, made once: `--model` skips
// calibration, which makes `hdm analyze` fast enough to run many times.
class Outputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: CTest runs each test as its own process, in parallel.
    dir_ = test::temp_dir("outputs_fixture_" + std::to_string(getpid()));
    trial_ = dir_ + "/walk.c3d";
    model_ = dir_ + "/model.toml";
    const test::CliRun s = run("synth --motion walk --strides 1 --rate 50 -o " + trial_);
    ASSERT_EQ(s.status, 0) << s.out;
    const test::CliRun m = run("model write-default " + model_ + " --mass 75");
    ASSERT_EQ(m.status, 0) << m.out;
  }
  // The fast analysis as argv words, into `out`.
  static std::vector<std::string> analyze_args(const std::string& out) {
    return {"analyze", trial_, "--model", model_, "--no-replay", "-o", out};
  }
  static std::string analyze_command(const std::string& out) {
    std::string s;
    for (const std::string& w : analyze_args(out)) s += w + " ";
    return s;
  }
  static std::string dir_, trial_, model_;
};
std::string Outputs::dir_, Outputs::trial_, Outputs::model_;

TEST_F(Outputs, CalibrateOverItsTrialIsRefused) {
  const std::string dir = test::temp_dir("calibrate");
  fs::copy_file(trial_, dir + "/x.c3d");
  const std::string before = sha256_file(dir + "/x.c3d");
  const test::CliRun r = run("calibrate " + dir + "/x.c3d --mass 75 -o " + dir + "/x.c3d");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr(dir + "/x.c3d: is the input " + dir + "/x.c3d"));
  EXPECT_THAT(r.out, HasSubstr("Give another output path"));
  EXPECT_EQ(sha256_file(dir + "/x.c3d"), before);
  // params.toml beside the model is an output too: the run's own parameter file is not replaced.
  test::write_file(dir + "/params.toml", "");
  const test::CliRun p = run("calibrate " + dir + "/x.c3d --params " + dir + "/params.toml -o " + dir + "/subject.toml");
  EXPECT_EQ(p.status, 1) << p.out;
  EXPECT_THAT(p.out, HasSubstr("params.toml: is the input"));
}

TEST_F(Outputs, ConvertInPlaceIsRefusedByAnyName) {
  const std::string dir = test::temp_dir("convert");
  fs::copy_file(trial_, dir + "/pig.c3d");
  fs::create_symlink(dir + "/pig.c3d", dir + "/link.c3d");
  fs::create_hard_link(dir + "/pig.c3d", dir + "/hard.c3d");
  const std::string before = sha256_file(dir + "/pig.c3d");
  for (const std::string& out : {dir + "/pig.c3d", dir + "/./pig.c3d", dir + "/link.c3d", dir + "/hard.c3d"}) {
    const test::CliRun r = run("convert " + dir + "/pig.c3d " + out);
    EXPECT_EQ(r.status, 1) << out << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(out + ": is the input " + dir + "/pig.c3d"));
  }
  EXPECT_EQ(sha256_file(dir + "/pig.c3d"), before);
  EXPECT_TRUE(fs::is_symlink(dir + "/link.c3d"));
  const test::CliRun ok = run("convert " + dir + "/pig.c3d " + dir + "/pig.trc");
  EXPECT_EQ(ok.status, 0) << ok.out;
}

// synth writes <stem>_true.mot beside the trial: made from that very table, it would replace it.
TEST_F(Outputs, SynthOverItsMotionTableIsRefused) {
  const std::string dir = test::temp_dir("synth");
  fs::copy_file(dir_ + "/walk_true.mot", dir + "/w_true.mot");
  const std::string before = sha256_file(dir + "/w_true.mot");
  const test::CliRun r = run("synth --motion " + dir + "/w_true.mot -o " + dir + "/w.c3d");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr(dir + "/w_true.mot: is the input " + dir + "/w_true.mot"));
  EXPECT_EQ(sha256_file(dir + "/w_true.mot"), before);
  EXPECT_FALSE(fs::exists(dir + "/w.c3d"));
}

TEST_F(Outputs, IkIntoTheTrialsFolderIsRefused) {
  const std::string dir = test::temp_dir("ik");
  fs::copy_file(trial_, dir + "/x.c3d");
  const test::CliRun r = run("ik " + dir + "/x.c3d --model " + model_ + " -o " + dir);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr(dir + ": the output folder holds the input " + dir + "/x.c3d"));
  EXPECT_THAT(r.out, HasSubstr("Choose another output folder"));
  EXPECT_TRUE(fs::exists(dir + "/x.c3d"));
  // The same folder named another way, and through the model given as an input.
  EXPECT_EQ(run("ik " + dir + "/x.c3d --model " + model_ + " -o " + dir + "/.").status, 1);
  EXPECT_EQ(run("ik " + trial_ + " --model " + model_ + " -o " + dir_).status, 1);
}

// The first run writes replay.sto, the second is told not to: nothing of the first may remain.
TEST_F(Outputs, ARerunLeavesNoStaleFile) {
  const std::string dir = test::temp_dir("rerun");
  const std::string out = dir + "/id";
  const test::CliRun a = run("id " + trial_ + " --model " + model_ + " -o " + out);
  ASSERT_EQ(a.status, 0) << a.out;
  ASSERT_TRUE(fs::exists(out + "/replay.sto"));
  const test::CliRun b = run("id " + trial_ + " --model " + model_ + " --no-replay -o " + out);
  ASSERT_EQ(b.status, 0) << b.out;
  EXPECT_FALSE(fs::exists(out + "/replay.sto"));
  EXPECT_TRUE(fs::exists(out + "/joint_torques.sto"));
  EXPECT_TRUE(verify_manifest(out).ok());
  EXPECT_EQ(staging_folders(dir, "id"), 0);
}

TEST_F(Outputs, APlantedTmpSymlinkIsNeverWrittenThrough) {
  const std::string dir = test::temp_dir("planted");
  test::write_file(dir + "/victim.txt", "keep me");
  // A file output: the old writer opened <path>.tmp, following the link.
  fs::create_symlink(dir + "/victim.txt", dir + "/t.c3d.tmp");
  fs::create_symlink(dir + "/victim.txt", dir + "/p.toml.tmp");
  const test::CliRun s = run("synth --motion static --seconds 0.2 -o " + dir + "/t.c3d");
  EXPECT_EQ(s.status, 0) << s.out;
  const test::CliRun p = run("params write " + dir + "/p.toml");
  EXPECT_EQ(p.status, 0) << p.out;
  EXPECT_EQ(read_text_file(dir + "/victim.txt"), "keep me");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir + "/t.c3d")));
  // A folder output: the run writes into a fresh staging folder, so a link planted in the old result
  // is never opened; the old result, holding a file its run did not write, is not replaced.
  const std::string out = dir + "/out";
  ASSERT_EQ(run(analyze_command(out)).status, 0);
  fs::create_symlink(dir + "/victim.txt", out + "/summary.json.tmp");
  const test::CliRun a = run(analyze_command(out));
  EXPECT_EQ(a.status, 1) << a.out;
  EXPECT_THAT(a.out, HasSubstr("holds files the last hdm run there did not write (summary.json.tmp)"));
  EXPECT_EQ(read_text_file(dir + "/victim.txt"), "keep me");
}

// The failure comes before the first stage: with progress forced on, a run that computes prints its
// stages' bars, and one whose output cannot be written prints none.
TEST_F(Outputs, AnUnwritableOutputFailsBeforeComputing) {
  ASSERT_EQ(setenv("HDM_PROGRESS", "1", 1), 0);
  const std::string dir = test::temp_dir("unwritable");
  const test::CliRun good = run(analyze_command(dir + "/good"));
  EXPECT_EQ(good.status, 0) << good.out;
  EXPECT_THAT(good.out, HasSubstr("pose fitting"));

  test::write_file(dir + "/file", "x");
  std::vector<std::pair<std::string, std::string>> cases{{dir + "/file/out", "is not a folder"}};
  if (fs::is_directory("/sys")) cases.emplace_back("/sys/hdm-test-out", "cannot write in the folder /sys");  // even for root
  for (const auto& [out, cause] : cases) {
    const test::CliRun r = run(analyze_command(out));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_THAT(r.out, HasSubstr(out + ": "));
    EXPECT_THAT(r.out, HasSubstr(cause));
    EXPECT_THAT(r.out, Not(HasSubstr("pose fitting")));
    EXPECT_THAT(r.out, Not(HasSubstr("inverse dynamics")));
  }
  const std::string cal_out = fs::is_directory("/sys") ? "/sys/subject.toml" : dir + "/file/subject.toml";
  const test::CliRun c = run("calibrate " + trial_ + " --mass 75 -o " + cal_out);
  EXPECT_EQ(c.status, 1) << c.out;
  EXPECT_THAT(c.out, HasSubstr(cal_out));
  EXPECT_THAT(c.out, Not(HasSubstr("calibration")));
  unsetenv("HDM_PROGRESS");
}

TEST_F(Outputs, AFolderOfOtherDataIsRefused) {
  const std::string dir = test::temp_dir("others");
  test::write_file(dir + "/thesis.tex", "years of work");
  const test::CliRun r = run(analyze_command(dir));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr(dir + ": the folder is not empty and is not an hdm output (it has no manifest.json)"));
  EXPECT_THAT(r.out, HasSubstr("choose a new or empty folder"));
  EXPECT_EQ(read_text_file(dir + "/thesis.tex"), "years of work");
}

TEST_F(Outputs, TheManifestListsEveryFileAndVerifies) {
  const std::string out = test::temp_dir("manifest") + "/out";
  ASSERT_EQ(run(analyze_command(out)).status, 0);
  const ManifestCheck c = verify_manifest(out);
  EXPECT_TRUE(c.ok()) << c.problems.front();
  EXPECT_THAT(c.manifest.command_line, HasSubstr("analyze " + trial_));
  EXPECT_THAT(c.manifest.command_line, HasSubstr("-o " + out));
  EXPECT_FALSE(c.manifest.hdm_version.empty());
  EXPECT_LE(c.manifest.started_utc, c.manifest.finished_utc);
  std::vector<std::string> paths;
  for (const ManifestFile& f : c.manifest.files) {
    paths.push_back(f.path);
    EXPECT_EQ(f.bytes, fs::file_size(out + "/" + f.path)) << f.path;
    EXPECT_EQ(f.sha256, sha256_file(out + "/" + f.path)) << f.path;
  }
  for (const char* f : {"summary.json", "report.html", "power.sto", "params.toml", "ik/angles.mot", "id/grf.mot", "id/id_summary.json"})
    EXPECT_THAT(paths, ::testing::Contains(f));
  const test::CliRun v = run("verify " + out);
  EXPECT_EQ(v.status, 0) << v.out;
  EXPECT_THAT(v.out, HasSubstr(std::to_string(paths.size()) + " files as the manifest lists them"));
}

TEST_F(Outputs, TheManifestFindsAModifiedFile) {
  const std::string out = test::temp_dir("modified") + "/out";
  ASSERT_EQ(run(analyze_command(out)).status, 0);
  std::string grf = read_text_file(out + "/id/grf.mot");
  grf[grf.size() - 2] = grf[grf.size() - 2] == '1' ? '2' : '1';  // one digit, same size
  test::write_file(out + "/id/grf.mot", grf);
  EXPECT_FALSE(verify_manifest(out).ok());
  const test::CliRun v = run("verify " + out);
  EXPECT_EQ(v.status, 1) << v.out;
  EXPECT_THAT(v.out, HasSubstr("id/grf.mot: SHA-256 differs from the manifest's"));
}

// --- interrupted runs -------------------------------------------------------------------------------

using test::spawn_hdm;
using test::wait_status;

// The manifest's text, or "" when the folder does not verify.
std::string whole_manifest(const std::string& out) {
  try {
    if (!verify_manifest(out).ok()) return "";
  } catch (const Error&) {
    return "";
  }
  return read_text_file(out + "/manifest.json");
}

// One complete run into `out`; returns its wall time in seconds (to place the kills, never asserted).
double complete_run(const std::vector<std::string>& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const int status = wait_status(spawn_hdm(args));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// SIGINT or SIGTERM while the run writes: the handler removes the staging folder, the process ends by
// the signal, and the output folder holds a whole result: the previous one, untouched, or, when the
// signal came after the new result was swapped in (the writing takes milliseconds), the new one whole.
// A result half replaced fails the manifest check either way.
void expect_signal_keeps_previous(const std::string& name, int sig, const std::vector<std::string>& args, const std::string& dir) {
  const std::string out = dir + "/out";
  std::string previous = whole_manifest(out);
  ASSERT_FALSE(previous.empty());
  int kept = 0, after_swap = 0, finished = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const pid_t pid = spawn_hdm(args);
    // Wait until the run is staging (it made its folder), then interrupt it.
    for (int i = 0; i < 2000 && staging_folders(dir, "out") == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(20 * attempt));
    kill(pid, sig);
    const int status = wait_status(pid);
    const std::string now = whole_manifest(out);
    EXPECT_FALSE(now.empty()) << name << ": the output folder must hold a whole result";
    EXPECT_EQ(staging_folders(dir, "out"), 0) << name << ": no staging folder is left";
    if (WIFEXITED(status)) {
      ++finished;  // it finished first (a very fast machine)
    } else {
      ASSERT_TRUE(WIFSIGNALED(status)) << name << " status " << status;
      EXPECT_EQ(WTERMSIG(status), sig) << name;
      ++(now == previous ? kept : after_swap);
    }
    previous = now;  // what the next attempt must leave whole
  }
  std::printf("%s: %d interrupted before the swap (previous result kept), %d after it (new result whole), %d finished first\n", name.c_str(),
              kept, after_swap, finished);
}

TEST_F(Outputs, SigintLeavesThePreviousResultAndNoStagingFolder) {
  const std::string dir = test::temp_dir("sigint");
  complete_run(analyze_args(dir + "/out"));
  expect_signal_keeps_previous("SIGINT", SIGINT, analyze_args(dir + "/out"), dir);
}

TEST_F(Outputs, SigtermLeavesThePreviousResultAndNoStagingFolder) {
  const std::string dir = test::temp_dir("sigterm");
  complete_run(analyze_args(dir + "/out"));
  expect_signal_keeps_previous("SIGTERM", SIGTERM, analyze_args(dir + "/out"), dir);
}

// kill -9 at 50 moments spread over a run (seeded): each time the folder holds the previous run whole
// (the same manifest, verified) or the new run whole (a new manifest, verified); never a mix.
class OutputsSlow : public Outputs {};

TEST_F(OutputsSlow, KillNineAtAnyMomentLeavesThePreviousOrTheNewResult) {
  const std::string dir = test::temp_dir("kill");
  const std::string out = dir + "/out";
  const std::vector<std::string> args = analyze_args(out);
  complete_run(args);
  const double seconds = complete_run(args);  // the second into an existing folder, as every try below
  std::string previous = whole_manifest(out);
  ASSERT_FALSE(previous.empty());
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> at(0.0, 1.3 * seconds);  // past the end too, to catch the swap
  int kept = 0, replaced = 0, finished = 0, attempts = 0;
  auto attempt = [&](double t) {
    const pid_t pid = spawn_hdm(args);
    std::this_thread::sleep_for(std::chrono::duration<double>(t));
    kill(pid, SIGKILL);
    const int status = wait_status(pid);
    finished += WIFEXITED(status);
    const std::string now = whole_manifest(out);
    ++attempts;
    if (now.empty()) return false;
    if (now == previous) {
      ++kept;
    } else {
      ++replaced;
      previous = now;
    }
    return true;
  };
  for (int i = 0; i < 50; ++i) {
    const double t = at(rng);
    ASSERT_TRUE(attempt(t)) << "try " << i << " (kill at " << t << " s): " << out << " is not a whole result";
  }
  // On a loaded machine the runs take longer than the unloaded one timed above, and every kill may come
  // before the swap: later kills then, until one run got through (the new result must appear whole).
  for (double t = 1.3 * seconds; replaced == 0 && t < 30 * seconds; t *= 1.5)
    ASSERT_TRUE(attempt(t)) << "a late try (kill at " << t << " s): " << out << " is not a whole result";
  std::cout << "kill -9 over a " << seconds << " s run, " << attempts << " tries: " << kept << " left the previous result, " << replaced
            << " the new one (" << finished << " had finished before the kill)\n";
  RecordProperty("kept", kept);
  RecordProperty("replaced", replaced);
  EXPECT_GT(kept, 0);
  EXPECT_GT(replaced, 0);
  // The staging folders the killed runs left go with the next run into the folder.
  complete_run(args);
  EXPECT_EQ(staging_folders(dir, "out"), 0);
  EXPECT_FALSE(whole_manifest(out).empty());
}

}  // namespace
}  // namespace hdm
