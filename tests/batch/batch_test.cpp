// hdm batch's input (batch/batch.h): the manifest, the folder scan and its naming rule, shards; and the
// Slurm scripts (batch/slurm.h), checked by bash's parser.
#include "hdm/batch/batch.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "hdm/batch/slurm.h"
#include "hdm/core/error.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace hdm {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BatchManifest, ReadsRowsWithPathsRelativeToTheManifest) {
  const std::string dir = test::temp_dir("manifest_rows");
  fs::create_directories(dir + "/data");
  test::write_file(dir + "/data/a.c3d", "x");
  test::write_file(dir + "/data/a_static.c3d", "x");
  test::write_file(dir + "/b.trc", "x");
  test::write_file(dir + "/m.csv",
                   "path,subject,mass_kg,static,markerset,support,options\n"
                   "# a comment\n"
                   "data/a.c3d,s1,72.5,data/a_static.c3d,cmu41,contact,filter_hz=6 contact.friction=0.8\n"
                   "\"b.trc\",s2,,,,,\n");
  const BatchInput in = read_batch_manifest(dir + "/m.csv");
  ASSERT_EQ(in.trials.size(), 2u);
  EXPECT_EQ(in.trials[0].path, fs::weakly_canonical(dir + "/data/a.c3d").string());
  EXPECT_EQ(in.trials[0].static_path, fs::weakly_canonical(dir + "/data/a_static.c3d").string());
  EXPECT_DOUBLE_EQ(*in.trials[0].mass_kg, 72.5);
  EXPECT_EQ(in.trials[0].support, "contact");
  EXPECT_EQ(in.trials[0].options, "filter_hz=6 contact.friction=0.8");
  EXPECT_EQ(in.trials[0].where, dir + "/m.csv line 3");
  EXPECT_FALSE(in.trials[1].mass_kg);
  EXPECT_EQ(in.trials[1].subject, "s2");
  // Only a path column is needed.
  test::write_file(dir + "/p.csv", "path\nb.trc\n");
  EXPECT_EQ(read_batch_manifest(dir + "/p.csv").trials.size(), 1u);
}

TEST(BatchManifest, NamesTheLineOfEachMistake) {
  const std::string dir = test::temp_dir("manifest_errors");
  test::write_file(dir + "/a.c3d", "x");
  auto check = [&](const std::string& text, const std::string& expected) {
    test::write_file(dir + "/m.csv", text);
    const std::string e = error_of([&] { (void)read_batch_manifest(dir + "/m.csv"); });
    EXPECT_NE(e.find(expected), std::string::npos) << "expected '" << expected << "' in: " << e;
  };
  check("path,weight\na.c3d,70\n", "line 1: unknown column 'weight'");
  check("subject\ns1\n", "no 'path' column");
  check("path,mass_kg\na.c3d,heavy\n", "line 2: mass_kg 'heavy' is not a body mass");
  check("path,mass_kg\na.c3d,7000\n", "line 2: mass_kg '7000'");
  check("path\nmissing.c3d\n", "line 2: no trial file");
  check("path,static\na.c3d,none.c3d\n", "line 2: no static trial file");
  check("path\na.c3d\n./a.c3d\n", "line 3: the trial");
  check("path,support\na.c3d,floating\n", "support 'floating' is none of");
  check("path\n", "lists no trials");
  check("", "is empty");
}

TEST(BatchScan, FindsTrialsSubjectsAndStaticTrialsByTheNamingRule) {
  const std::string dir = test::temp_dir("scan");
  fs::create_directories(dir + "/alice");
  for (const char* f : {"02_01.c3d", "02_02.C3D", "subject01_walk1.trc", "subject01_static.trc", "notes.txt", "alice/walk1.c3d",
                        "alice/Calibration.c3d"})
    test::write_file(dir + "/" + f, "x");
  BatchInput in = scan_batch_folder(dir);
  ASSERT_EQ(in.trials.size(), 4u);
  std::map<std::string, BatchTrial> by_name;
  for (const BatchTrial& t : in.trials) by_name[fs::path(t.path).filename().string()] = t;
  EXPECT_EQ(by_name["02_01.c3d"].subject, "02");
  EXPECT_EQ(by_name["02_02.C3D"].subject, "02");
  EXPECT_TRUE(by_name["02_01.c3d"].static_path.empty());
  EXPECT_EQ(by_name["subject01_walk1.trc"].subject, "subject01");
  EXPECT_EQ(fs::path(by_name["subject01_walk1.trc"].static_path).filename(), "subject01_static.trc");
  EXPECT_EQ(by_name["walk1.c3d"].subject, "alice");
  EXPECT_EQ(fs::path(by_name["walk1.c3d"].static_path).filename(), "Calibration.c3d");
  // subjects.csv beats the rule.
  test::write_file(dir + "/subjects.csv", "subject,mass_kg,static\n02,68.5,alice/Calibration.c3d\n");
  in = scan_batch_folder(dir);
  for (const BatchTrial& t : in.trials)
    if (t.subject == "02") {
      EXPECT_DOUBLE_EQ(*t.mass_kg, 68.5);
      EXPECT_EQ(fs::path(t.static_path).filename(), "Calibration.c3d");
    }
  EXPECT_NE(error_of([&] { (void)scan_batch_folder(test::temp_dir("scan_empty")); }).find("holds no .c3d or .trc trial"), std::string::npos);
}

TEST(BatchShard, ParsesITheOfK) {
  EXPECT_EQ(parse_shard("0/4"), std::make_pair(0, 4));
  EXPECT_EQ(parse_shard("3/4"), std::make_pair(3, 4));
  for (const char* bad : {"4/4", "-1/4", "1", "1/0", "a/b", "1/4x", ""}) EXPECT_THROW((void)parse_shard(bad), Error) << bad;
}

// bash -n parses the script without running it.
void expect_valid_bash(const std::string& path) {
  const int rc = std::system(("bash -n '" + path + "' 2>&1").c_str());
  EXPECT_EQ(rc, 0) << path;
}

TEST(BatchSlurm, WritesAnArrayWhoseTaskIRunsShardIOfK) {
  SlurmOptions o;
  o.hdm = "/opt/hdm/bin/hdm";
  o.input = "/data/my archive/manifest.csv";
  o.out = "/scratch/out";
  o.catalog = "postgresql://lab@db:5432/hdm";
  o.partition = "long";
  o.array = 8;
  o.time = "1-00:00:00";
  o.cpus_per_task = 4;
  o.batch_args = {"--set", "contact.friction=0.8"};
  const SlurmScripts s = slurm_scripts(o);
  EXPECT_NE(s.array_script.find("#SBATCH --array=0-7\n"), std::string::npos);
  EXPECT_NE(s.array_script.find("#SBATCH --partition=long\n"), std::string::npos);
  EXPECT_NE(s.array_script.find("#SBATCH --time=1-00:00:00\n"), std::string::npos);
  EXPECT_NE(s.array_script.find("#SBATCH --cpus-per-task=4\n"), std::string::npos);
  EXPECT_NE(s.array_script.find("--shard \"$SLURM_ARRAY_TASK_ID/8\""), std::string::npos);
  EXPECT_NE(s.array_script.find("'/data/my archive/manifest.csv'"), std::string::npos);
  EXPECT_NE(s.array_script.find("--catalog postgresql://lab@db:5432/hdm"), std::string::npos);
  EXPECT_NE(s.array_script.find("--set contact.friction=0.8"), std::string::npos);
  EXPECT_TRUE(s.merge_script.empty()) << "a shared PostgreSQL catalog needs no merge";
  const std::string dir = test::temp_dir("slurm_scripts");
  test::write_file(dir + "/a.sbatch", s.array_script);
  expect_valid_bash(dir + "/a.sbatch");
  // SQLite: a catalog per shard and a merge job.
  o.catalog.clear();
  const SlurmScripts q = slurm_scripts(o);
  EXPECT_NE(q.array_script.find("catalog-shard-\"$SLURM_ARRAY_TASK_ID\".sqlite"), std::string::npos);
  EXPECT_NE(q.merge_script.find("catalog merge"), std::string::npos);
  test::write_file(dir + "/m.sbatch", q.merge_script);
  expect_valid_bash(dir + "/m.sbatch");
  o.time = "soon";
  EXPECT_THROW((void)slurm_scripts(o), Error);
  o.time = "10:00";
  o.partition = "a;rm -rf /";
  EXPECT_THROW((void)slurm_scripts(o), Error);
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

}  // namespace
}  // namespace hdm
