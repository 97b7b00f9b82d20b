// The batch catalog (batch/catalog.h) in SQLite: its schema and migrations, registration and resume
// rules, claims, results, the summary and the merge of shards. PostgreSQL runs the same code against a
// real server in tests/batch/services_test.py.
#include "hdm/batch/catalog.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "support/test_support.h"

namespace hdm {
namespace {

CatalogEntry entry(const std::string& path, const std::string& sha = "aaa", const std::string& shard = "") {
  CatalogEntry e;
  e.path = path;
  e.input_sha256 = sha;
  e.subject = "s1";
  e.options_key = "k1";
  e.hdm_version = "0.1.0";
  e.shard = shard;
  e.output_dir = "/out/" + path;
  return e;
}

nlohmann::json summary(double work) {
  return {{"frames", 100},
          {"mass_kg", 70.0},
          {"marker_rms_m", 0.004},
          {"total_positive_work_j", work},
          {"total_positive_work_j_per_kg", work / 70.0},
          {"residual_work_j", {{"positive_j", 1.5}, {"negative_j", -0.5}}},
          {"quality", {{"passed", true}}},
          {"spatiotemporal", {{"both", {{"speed_m_s", {{"mean", 1.25}, {"sd", 0.1}, {"n", 2}}}}}}},
          {"work_by_joint", {{"knee_r", {{"positive_j", 10.0}, {"negative_j", -20.0}, {"net_j", -10.0}, {"absolute_j", 30.0}}}}},
          {"diagnostics", {{{"severity", "warning"}, {"code", "gap"}, {"message", "a gap"}, {"frame", 7}}}},
          {"lost_track_frame", nullptr}};
}

TEST(Catalog, MakesTheSchemaOnceAndRefusesANewerOne) {
  const std::string db = test::temp_dir("catalog_schema") + "/c.sqlite";
  {
    Catalog c(db);
    EXPECT_EQ(c.schema_version(), catalog_schema_version());
  }
  Catalog again(db);  // opening again applies nothing twice
  EXPECT_EQ(again.schema_version(), catalog_schema_version());
  EXPECT_EQ(sql_number(again.query("SELECT COUNT(*) FROM schema_migrations").rows[0][0]), catalog_schema_version());
  again.query("INSERT INTO schema_migrations (version, applied_utc) VALUES (999, 'x')");
  try {
    Catalog newer(db);
    FAIL() << "a catalog from a newer hdm was opened";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("newer than this hdm"), std::string::npos) << e.what();
  }
}

TEST(Catalog, ClaimsEachPendingTrialOnceAndRecordsResults) {
  Catalog c(test::temp_dir("catalog_claim") + "/c.sqlite");
  const auto reg = c.register_trials({entry("/a.c3d"), entry("/b.c3d"), entry("/c.c3d", "x", "1/2")}, "host", 3600);
  EXPECT_EQ(reg.added, 3);
  const std::int64_t run = c.begin_run({"0.1.0", "p", "sha", "host", 1, "cmd", "src", "", 1});
  const auto a = c.claim("", run, "host:1:0");
  const auto b = c.claim("", run, "host:1:1");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->entry.path, "/a.c3d");
  EXPECT_EQ(b->entry.path, "/b.c3d");
  EXPECT_FALSE(c.claim("", run, "host:1:0")) << "the other shard's trial is not claimed";
  c.finish(a->id, summary(700.0), 1.5);
  c.fail_trial(b->id, "b.c3d: truncated", 0.1);
  const auto counts = c.counts();
  EXPECT_EQ(counts.done, 1);
  EXPECT_EQ(counts.failed, 1);
  EXPECT_EQ(counts.pending, 1);
  const SqlResult r = c.query(
      "SELECT total_positive_work_j, residual_positive_work_j, speed_m_s, quality_passed, lost_track_frame FROM results WHERE trial_id = " +
      std::to_string(a->id));
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_DOUBLE_EQ(sql_number(r.rows[0][0]), 700.0);
  EXPECT_DOUBLE_EQ(sql_number(r.rows[0][1]), 1.5);
  EXPECT_DOUBLE_EQ(sql_number(r.rows[0][2]), 1.25);
  EXPECT_EQ(sql_number(r.rows[0][3]), 1);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(r.rows[0][4]));
  EXPECT_DOUBLE_EQ(sql_number(c.query("SELECT negative_j FROM joint_work WHERE joint = 'knee_r'").rows.at(0).at(0)), -20.0);
  EXPECT_EQ(sql_text(c.query("SELECT message FROM diagnostics").rows.at(0).at(0)), "a gap");
  EXPECT_EQ(sql_text(c.query("SELECT error FROM trials WHERE path = '/b.c3d'").rows.at(0).at(0)), "b.c3d: truncated");
}

TEST(Catalog, ClaimsTheLargestTrialFirst) {
  Catalog c(test::temp_dir("catalog_lpt") + "/c.sqlite");
  CatalogEntry small = entry("/small"), large = entry("/large"), medium = entry("/medium");
  small.input_bytes = 10;
  large.input_bytes = 1000;
  medium.input_bytes = 100;
  c.register_trials({small, large, medium}, "host", 3600);
  const std::int64_t run = c.begin_run({"0.1.0", "p", "sha", "host", 1, "cmd", "src", "", 1});
  EXPECT_EQ(c.claim("", run, "w")->entry.path, "/large");
  EXPECT_EQ(c.claim("", run, "w")->entry.path, "/medium");
  EXPECT_EQ(c.claim("", run, "w")->entry.path, "/small");
}

TEST(Catalog, ResumeKeepsDoneTrialsAndRedoesChangedFailedAndAbandonedOnes) {
  Catalog c(test::temp_dir("catalog_resume") + "/c.sqlite");
  c.register_trials({entry("/a"), entry("/b"), entry("/c"), entry("/d")}, "host", 3600);
  const std::int64_t run = c.begin_run({"0.1.0", "p", "sha", "host", 1, "cmd", "src", "", 1});
  const auto a = c.claim("", run, "host:1:0");
  const auto b = c.claim("", run, "host:1:0");
  const auto cc = c.claim("", run, "host:1:0");
  const auto d = c.claim("", run, fmt::format("host:{}:0", getpid()));  // a live process
  c.finish(a->id, summary(1.0), 1.0);
  c.fail_trial(b->id, "bad", 1.0);
  // c: left running by pid 1's worker... pid 1 is alive, so make it a pid that cannot exist.
  c.query("UPDATE trials SET claimed_by = 'host:999999999:0' WHERE id = " + std::to_string(cc->id));
  // The same inputs again: a stays done, b (failed) is retried, c (its process gone) is taken again,
  // d (its process alive) is left to it.
  auto reg = c.register_trials({entry("/a"), entry("/b"), entry("/c"), entry("/d")}, "host", 3600);
  EXPECT_EQ(reg.kept_done, 1);
  EXPECT_EQ(reg.reset, 1);
  EXPECT_EQ(reg.recovered, 1);
  EXPECT_EQ(c.counts().done, 1);
  EXPECT_EQ(c.counts().pending, 2);
  EXPECT_EQ(c.counts().running, 1);
  // Without retrying failures (--resume), a failure stays.
  const auto b2 = c.claim("", run, "host:1:0");
  c.fail_trial(b2->id, "bad", 1.0);
  reg = c.register_trials({entry("/b")}, "host", 3600, /*retry_failed=*/false);
  EXPECT_EQ(reg.reset, 0);
  EXPECT_EQ(c.counts().failed, 1);
  // A changed input (another hash) makes a done trial pending again.
  reg = c.register_trials({entry("/a", "changed")}, "host", 3600);
  EXPECT_EQ(reg.reset, 1);
  EXPECT_EQ(sql_text(c.query("SELECT status FROM trials WHERE path = '/a'").rows[0][0]), "pending");
  // A claim older than the stale time, on another host, is taken again.
  c.query("UPDATE trials SET claimed_by = 'elsewhere:5:0', claimed_at_s = 1 WHERE path = '/d'");
  reg = c.register_trials({entry("/d")}, "host", 3600);
  EXPECT_EQ(reg.recovered, 1);
}

TEST(Catalog, SummaryCountsFailuresByErrorAndFiguresBySubject) {
  Catalog c(test::temp_dir("catalog_summary") + "/c.sqlite");
  c.register_trials({entry("/a"), entry("/b"), entry("/c")}, "host", 3600);
  const std::int64_t run = c.begin_run({"0.1.0", "p", "sha", "host", 1, "cmd", "src", "", 1});
  c.finish(c.claim("", run, "w")->id, summary(700.0), 1.0);
  c.finish(c.claim("", run, "w")->id, summary(770.0), 1.0);
  c.fail_trial(c.claim("", run, "w")->id, "truncated", 1.0);
  const nlohmann::json s = catalog_summary(c);
  EXPECT_EQ(s["trials"]["done"], 2);
  EXPECT_EQ(s["failures_by_error"][0]["error"], "truncated");
  EXPECT_EQ(s["figures"]["total_positive_work_j"]["n"], 2);
  EXPECT_DOUBLE_EQ(s["figures"]["total_positive_work_j"]["mean"].get<double>(), 735.0);
  EXPECT_DOUBLE_EQ(s["figures"]["total_positive_work_j"]["median"].get<double>(), 735.0);
  EXPECT_NEAR(s["subjects"][0]["mean_positive_work_j_per_kg"].get<double>(), 735.0 / 70.0, 1e-12);
  EXPECT_NE(catalog_summary_text(s).find("1 × truncated"), std::string::npos);
}

TEST(Catalog, MergeTakesEveryShardAndTheLatestFinishOfATrial) {
  const std::string dir = test::temp_dir("catalog_merge");
  for (int shard = 0; shard < 2; ++shard) {
    Catalog c(dir + "/s" + std::to_string(shard) + ".sqlite");
    c.register_trials({entry("/t" + std::to_string(shard)), entry("/common")}, "host", 3600);
    const std::int64_t run = c.begin_run({"0.1.0", "p", "sha", "host", 1, "cmd", "src", "", 1});
    for (int k = 0; k < 2; ++k) {
      const auto t = c.claim("", run, "w");
      if (t->entry.path == "/common" && shard == 0)
        c.fail_trial(t->id, "first try", 1.0);
      else
        c.finish(t->id, summary(100.0 * (shard + 1)), 1.0);
    }
  }
  EXPECT_EQ(merge_catalogs({dir + "/s0.sqlite", dir + "/s1.sqlite"}, dir + "/all.sqlite"), 3);
  Catalog all(dir + "/all.sqlite");
  EXPECT_EQ(all.counts().done, 3);
  EXPECT_EQ(sql_text(all.query("SELECT status FROM trials WHERE path = '/common'").rows[0][0]), "done");
  EXPECT_DOUBLE_EQ(sql_number(all.query("SELECT r.total_positive_work_j FROM results r JOIN trials t ON t.id = r.trial_id WHERE t.path = '/t1'")
                                  .rows[0][0]),
                   200.0);
  EXPECT_EQ(sql_number(all.query("SELECT COUNT(*) FROM joint_work").rows[0][0]), 3);
  EXPECT_EQ(sql_number(all.query("SELECT COUNT(*) FROM runs").rows[0][0]), 2);
  EXPECT_THROW(merge_catalogs({dir + "/missing.sqlite"}, dir + "/x.sqlite"), Error);
}

TEST(Catalog, QueryResultsAsCsvAndJson) {
  SqlResult r;
  r.columns = {"path", "n", "x", "none"};
  r.rows = {{std::string("a,\"b\""), std::int64_t{3}, 0.5, std::monostate{}}};
  EXPECT_EQ(sql_result_csv(r), "path,n,x,none\n\"a,\"\"b\"\"\",3,0.5,\n");
  const nlohmann::json j = sql_result_json(r);
  EXPECT_EQ(j[0]["n"], 3);
  EXPECT_TRUE(j[0]["none"].is_null());
  EXPECT_DOUBLE_EQ(j[0]["x"].get<double>(), 0.5);
}

TEST(Catalog, BadUrlsAndFoldersAreNamed) {
  EXPECT_THROW(Catalog("/no/such/folder/c.sqlite"), Error);
  try {
    (void)catalog_url_for(test::temp_dir("catalog_none"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds no catalog"), std::string::npos);
  }
  try {
    Catalog c("postgresql://nobody@127.0.0.1:1/none?connect_timeout=2");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect to the PostgreSQL catalog"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hdm
