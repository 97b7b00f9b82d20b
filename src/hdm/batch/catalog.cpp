#include "hdm/batch/catalog.h"

#include <fmt/format.h>
#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "hdm/core/error.h"
#include "hdm/core/manifest.h"

namespace hdm {
namespace {

// The migrations, in order; {id}, {int} and {real} are the dialect's types. Never edit one that has
// shipped: add the next.
const std::vector<std::string>& migrations() {
  static const std::vector<std::string> m = {
      // 1: the first schema.
      R"(
CREATE TABLE runs (
  id {id},
  hdm_version TEXT NOT NULL,
  parameters TEXT NOT NULL,
  params_sha256 TEXT,
  host TEXT NOT NULL,
  pid {int},
  command TEXT,
  source TEXT,
  shard TEXT,
  jobs {int},
  started_utc TEXT NOT NULL,
  finished_utc TEXT,
  trials_done {int},
  trials_failed {int},
  wall_s {real});
CREATE TABLE trials (
  id {id},
  path TEXT NOT NULL UNIQUE,
  input_sha256 TEXT NOT NULL,
  input_bytes {int},
  subject TEXT,
  mass_kg {real},
  static_path TEXT,
  markerset TEXT,
  support TEXT,
  options TEXT,
  options_key TEXT NOT NULL,
  hdm_version TEXT NOT NULL,
  shard TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('pending', 'running', 'done', 'failed')),
  error TEXT,
  wall_s {real},
  output_dir TEXT,
  run_id {int} REFERENCES runs(id),
  claimed_by TEXT,
  claimed_utc TEXT,
  claimed_at_s {real},
  finished_utc TEXT,
  attempts {int} NOT NULL DEFAULT 0);
CREATE INDEX trials_claim ON trials (shard, status, input_bytes, id);
CREATE TABLE results (
  trial_id {int} PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,
  frames {int},
  rate_hz {real},
  mass_kg {real},
  marker_rms_m {real},
  marker_max_m {real},
  mean_vertical_grf_over_weight {real},
  peak_vertical_grf_over_weight {real},
  residual_force_rms_n {real},
  residual_torque_rms_nm {real},
  residual_saturated_fraction {real},
  total_positive_work_j {real},
  total_negative_work_j {real},
  total_net_work_j {real},
  total_absolute_work_j {real},
  total_positive_work_j_per_kg {real},
  residual_positive_work_j {real},
  residual_negative_work_j {real},
  strides {int},
  lost_track_frame {int},
  quality_passed {int},
  speed_m_s {real},
  cadence_steps_per_min {real},
  stride_time_s {real},
  stride_length_m {real},
  step_length_m {real},
  step_width_m {real},
  stance_percent {real},
  double_support_percent {real},
  analysis_seconds {real},
  summary_json TEXT);
CREATE TABLE joint_work (
  trial_id {int} NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  joint TEXT NOT NULL,
  positive_j {real},
  negative_j {real},
  net_j {real},
  absolute_j {real},
  PRIMARY KEY (trial_id, joint));
CREATE TABLE diagnostics (
  trial_id {int} NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  seq {int} NOT NULL,
  severity TEXT,
  code TEXT,
  message TEXT,
  frame {int},
  PRIMARY KEY (trial_id, seq));
)",
  };
  return m;
}

std::string dialect_sql(std::string sql, SqlDialect d) {
  const bool pg = d == SqlDialect::kPostgres;
  const std::pair<const char*, const char*> subs[] = {
      {"{id}", pg ? "BIGSERIAL PRIMARY KEY" : "INTEGER PRIMARY KEY AUTOINCREMENT"},
      {"{int}", pg ? "BIGINT" : "INTEGER"},
      {"{real}", pg ? "DOUBLE PRECISION" : "REAL"}};
  for (const auto& [from, to] : subs)
    for (std::size_t at = sql.find(from); at != std::string::npos; at = sql.find(from, at)) sql.replace(at, std::strlen(from), to);
  return sql;
}

// One transaction: BEGIN IMMEDIATE in SQLite (the write lock now, so two writers wait rather than
// deadlock), BEGIN in PostgreSQL; rolled back unless committed.
class Transaction {
 public:
  explicit Transaction(SqlDatabase& db) : db_(db) { db_.exec_script(db_.dialect() == SqlDialect::kSqlite ? "BEGIN IMMEDIATE" : "BEGIN"); }
  ~Transaction() {
    if (!done_) try {
        db_.exec_script("ROLLBACK");
      } catch (...) {
      }
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    db_.exec_script("COMMIT");
    done_ = true;
  }

 private:
  SqlDatabase& db_;
  bool done_ = false;
};

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

SqlValue opt(const std::optional<double>& v) { return v ? SqlValue(*v) : SqlValue(); }
SqlValue text_or_null(const std::string& s) { return s.empty() ? SqlValue() : SqlValue(s); }

std::string text_at(const std::vector<SqlValue>& row, std::size_t i) { return sql_text(row[i]); }

// A worker "host:pid:thread" whose process on this host is gone.
bool claim_is_dead(const std::string& claimed_by, const std::string& host) {
  const std::size_t a = claimed_by.rfind(':');
  if (a == std::string::npos) return false;
  const std::size_t b = claimed_by.rfind(':', a - 1);
  if (b == std::string::npos || claimed_by.substr(0, b) != host) return false;
  const long pid = std::strtol(claimed_by.c_str() + b + 1, nullptr, 10);
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

constexpr const char* kTrialColumns =
    "id, path, input_sha256, subject, mass_kg, static_path, markerset, support, options, options_key, hdm_version, shard, "
    "output_dir, status, error, wall_s";

CatalogTrial trial_from_row(const std::vector<SqlValue>& r) {
  CatalogTrial t;
  t.id = std::get<std::int64_t>(r[0]);
  CatalogEntry& e = t.entry;
  e.path = text_at(r, 1);
  e.input_sha256 = text_at(r, 2);
  e.subject = text_at(r, 3);
  if (!std::holds_alternative<std::monostate>(r[4])) e.mass_kg = sql_number(r[4]);
  e.static_path = text_at(r, 5);
  e.markerset = text_at(r, 6);
  e.support = text_at(r, 7);
  e.options = text_at(r, 8);
  e.options_key = text_at(r, 9);
  e.hdm_version = text_at(r, 10);
  e.shard = text_at(r, 11);
  e.output_dir = text_at(r, 12);
  t.status = text_at(r, 13);
  t.error = text_at(r, 14);
  t.wall_s = std::holds_alternative<std::monostate>(r[15]) ? 0.0 : sql_number(r[15]);
  return t;
}

// A summary.json number (null or absent: NULL).
SqlValue number_at(const nlohmann::json& j, const nlohmann::json::json_pointer& p) {
  if (!j.contains(p)) return {};
  const nlohmann::json& v = j.at(p);
  if (v.is_number_integer()) return static_cast<std::int64_t>(v.get<std::int64_t>());
  if (v.is_number()) return v.get<double>();
  if (v.is_boolean()) return static_cast<std::int64_t>(v.get<bool>() ? 1 : 0);
  return {};
}

// The results columns, each from its place in summary.json.
const std::vector<std::pair<std::string, std::string>>& result_columns() {
  static const std::vector<std::pair<std::string, std::string>> c = {
      {"frames", "/frames"},
      {"rate_hz", "/rate_hz"},
      {"mass_kg", "/mass_kg"},
      {"marker_rms_m", "/marker_rms_m"},
      {"marker_max_m", "/marker_max_m"},
      {"mean_vertical_grf_over_weight", "/mean_vertical_grf_over_weight"},
      {"peak_vertical_grf_over_weight", "/peak_vertical_grf_over_weight"},
      {"residual_force_rms_n", "/residual_force_rms_n"},
      {"residual_torque_rms_nm", "/residual_torque_rms_nm"},
      {"residual_saturated_fraction", "/residual_saturated_fraction"},
      {"total_positive_work_j", "/total_positive_work_j"},
      {"total_negative_work_j", "/total_negative_work_j"},
      {"total_net_work_j", "/total_net_work_j"},
      {"total_absolute_work_j", "/total_absolute_work_j"},
      {"total_positive_work_j_per_kg", "/total_positive_work_j_per_kg"},
      {"residual_positive_work_j", "/residual_work_j/positive_j"},
      {"residual_negative_work_j", "/residual_work_j/negative_j"},
      {"strides", "/strides"},
      {"lost_track_frame", "/lost_track_frame"},
      {"quality_passed", "/quality/passed"},
      {"speed_m_s", "/spatiotemporal/both/speed_m_s/mean"},
      {"cadence_steps_per_min", "/spatiotemporal/both/cadence_steps_per_min/mean"},
      {"stride_time_s", "/spatiotemporal/both/stride_time_s/mean"},
      {"stride_length_m", "/spatiotemporal/both/stride_length_m/mean"},
      {"step_length_m", "/spatiotemporal/both/step_length_m/mean"},
      {"step_width_m", "/spatiotemporal/both/step_width_m/mean"},
      {"stance_percent", "/spatiotemporal/both/stance_percent/mean"},
      {"double_support_percent", "/spatiotemporal/both/double_support_percent/mean"},
      {"analysis_seconds", "/total_seconds"}};
  return c;
}

void insert_diagnostics(SqlDatabase& db, std::int64_t trial_id, const nlohmann::json& diagnostics) {
  db.query("DELETE FROM diagnostics WHERE trial_id = $1", {trial_id});
  if (!diagnostics.is_array()) return;
  std::int64_t seq = 0;
  for (const nlohmann::json& d : diagnostics) {
    db.query("INSERT INTO diagnostics (trial_id, seq, severity, code, message, frame) VALUES ($1, $2, $3, $4, $5, $6)",
             {trial_id, seq++, d.value("severity", std::string()), d.value("code", std::string()), d.value("message", std::string()),
              d.contains("frame") ? SqlValue(static_cast<std::int64_t>(d["frame"].get<long long>())) : SqlValue()});
  }
}

}  // namespace

int catalog_schema_version() { return static_cast<int>(migrations().size()); }

Catalog::Catalog(const std::string& url) : url_(url), db_(open_sql_database(url)) { migrate(); }
Catalog::~Catalog() = default;
Catalog::Catalog(Catalog&&) noexcept = default;
Catalog& Catalog::operator=(Catalog&&) noexcept = default;

void Catalog::migrate() {
  SqlDatabase& db = *db_;
  const bool pg = db.dialect() == SqlDialect::kPostgres;
  // Two processes starting at once must not both migrate: SQLite's write lock, PostgreSQL's advisory lock.
  Transaction tx(db);
  if (pg) db.query("SELECT pg_advisory_xact_lock(4815162342)");
  db.exec_script("CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, applied_utc TEXT NOT NULL)");
  const SqlResult r = db.query("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
  const int have = static_cast<int>(sql_number(r.rows.at(0).at(0)));
  const int want = catalog_schema_version();
  if (have > want)
    fail("the catalog {} has schema version {}, newer than this hdm's ({}); use the hdm that wrote it or a newer one", db.describe(),
         have, want);
  for (int v = have + 1; v <= want; ++v) {
    db.exec_script(dialect_sql(migrations()[static_cast<std::size_t>(v - 1)], db.dialect()));
    db.query("INSERT INTO schema_migrations (version, applied_utc) VALUES ($1, $2)", {static_cast<std::int64_t>(v), utc_now_iso8601()});
  }
  tx.commit();
}

int Catalog::schema_version() {
  return static_cast<int>(sql_number(db_->query("SELECT COALESCE(MAX(version), 0) FROM schema_migrations").rows.at(0).at(0)));
}

std::int64_t Catalog::begin_run(const CatalogRunInfo& i) {
  const SqlResult r = db_->query(
      "INSERT INTO runs (hdm_version, parameters, params_sha256, host, pid, command, source, shard, jobs, started_utc) "
      "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10) RETURNING id",
      {i.hdm_version, i.parameters, i.params_sha256, i.host, i.pid, i.command, i.source, i.shard, static_cast<std::int64_t>(i.jobs),
       utc_now_iso8601()});
  return std::get<std::int64_t>(r.rows.at(0).at(0));
}

void Catalog::end_run(std::int64_t run_id, int done, int failed, double wall_s) {
  db_->query("UPDATE runs SET finished_utc = $1, trials_done = $2, trials_failed = $3, wall_s = $4 WHERE id = $5",
             {utc_now_iso8601(), static_cast<std::int64_t>(done), static_cast<std::int64_t>(failed), wall_s, run_id});
}

CatalogRegistration Catalog::register_trials(const std::vector<CatalogEntry>& entries, const std::string& host, double stale_after_s,
                                             bool retry_failed) {
  SqlDatabase& db = *db_;
  CatalogRegistration reg;
  Transaction tx(db);
  const double now = now_s();
  for (const CatalogEntry& e : entries) {
    const std::vector<SqlValue> values = {e.path,
                                          e.input_sha256,
                                          text_or_null(e.subject),
                                          opt(e.mass_kg),
                                          text_or_null(e.static_path),
                                          text_or_null(e.markerset),
                                          text_or_null(e.support),
                                          text_or_null(e.options),
                                          e.options_key,
                                          e.hdm_version,
                                          e.shard,
                                          e.output_dir,
                                          e.input_bytes};
    const SqlResult inserted = db.query(
        "INSERT INTO trials (path, input_sha256, subject, mass_kg, static_path, markerset, support, options, options_key, hdm_version, "
        "shard, output_dir, input_bytes, status) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, 'pending') "
        "ON CONFLICT (path) DO NOTHING RETURNING id",
        values);
    if (!inserted.rows.empty()) {
      ++reg.added;
      continue;
    }
    const SqlResult old = db.query(
        "SELECT id, status, input_sha256, options_key, hdm_version, shard, output_dir, claimed_by, claimed_at_s FROM trials WHERE path = $1",
        {e.path});
    const auto& r = old.rows.at(0);
    const std::int64_t id = std::get<std::int64_t>(r[0]);
    const std::string status = text_at(r, 1);
    const bool same = text_at(r, 2) == e.input_sha256 && text_at(r, 3) == e.options_key && text_at(r, 4) == e.hdm_version &&
                      text_at(r, 5) == e.shard && text_at(r, 6) == e.output_dir;
    bool redo = !same;
    if (same && status == "failed") redo = retry_failed;
    if (same && status == "running") {
      const double at = sql_number(r[8]);
      const bool stale = claim_is_dead(text_at(r, 7), host) || (std::isfinite(at) && now - at > stale_after_s);
      if (!stale) continue;  // another live process works on it
      ++reg.recovered;
      redo = true;
    } else if (same && status == "done") {
      ++reg.kept_done;
    } else if (same && status == "pending") {
      continue;
    } else if (redo) {
      ++reg.reset;
    }
    if (!redo) continue;
    std::vector<SqlValue> update(values.begin() + 1, values.end());
    update.emplace_back(id);
    db.query(
        "UPDATE trials SET input_sha256 = $1, subject = $2, mass_kg = $3, static_path = $4, markerset = $5, support = $6, options = $7, "
        "options_key = $8, hdm_version = $9, shard = $10, output_dir = $11, input_bytes = $12, status = 'pending', error = NULL, "
        "claimed_by = NULL, claimed_utc = NULL, claimed_at_s = NULL WHERE id = $13",
        update);
  }
  tx.commit();
  return reg;
}

std::optional<CatalogTrial> Catalog::claim(const std::string& shard, std::int64_t run_id, const std::string& worker) {
  SqlDatabase& db = *db_;
  const std::vector<SqlValue> params = {worker, utc_now_iso8601(), now_s(), run_id, shard};
  if (db.dialect() == SqlDialect::kPostgres) {
    // One statement: the row lock makes a trial one worker's, and SKIP LOCKED lets the others take the next.
    const SqlResult r = db.query(std::string("UPDATE trials SET status = 'running', claimed_by = $1, claimed_utc = $2, claimed_at_s = $3, "
                                             "run_id = $4, attempts = attempts + 1 WHERE id = (SELECT id FROM trials WHERE shard = $5 "
                                             "AND status = 'pending' ORDER BY input_bytes DESC, id LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING ") +
                                     kTrialColumns,
                                 params);
    if (r.rows.empty()) return std::nullopt;
    return trial_from_row(r.rows[0]);
  }
  Transaction tx(db);
  const SqlResult next = db.query("SELECT id FROM trials WHERE shard = $1 AND status = 'pending' ORDER BY input_bytes DESC, id LIMIT 1", {shard});
  if (next.rows.empty()) return std::nullopt;
  std::vector<SqlValue> update(params.begin(), params.end() - 1);
  update.push_back(next.rows[0][0]);
  const SqlResult r = db.query(std::string("UPDATE trials SET status = 'running', claimed_by = $1, claimed_utc = $2, claimed_at_s = $3, "
                                           "run_id = $4, attempts = attempts + 1 WHERE id = $5 RETURNING ") +
                                   kTrialColumns,
                               update);
  tx.commit();
  return trial_from_row(r.rows.at(0));
}

void Catalog::finish(std::int64_t trial_id, const nlohmann::json& summary, double wall_s) {
  SqlDatabase& db = *db_;
  Transaction tx(db);
  std::string columns = "trial_id";
  std::string marks = "$1";
  std::vector<SqlValue> values = {trial_id};
  for (const auto& [column, pointer] : result_columns()) {
    columns += ", " + column;
    values.push_back(number_at(summary, nlohmann::json::json_pointer(pointer)));
    marks += fmt::format(", ${}", values.size());
  }
  columns += ", summary_json";
  values.emplace_back(summary.dump());
  marks += fmt::format(", ${}", values.size());
  db.query("DELETE FROM results WHERE trial_id = $1", {trial_id});
  db.query(fmt::format("INSERT INTO results ({}) VALUES ({})", columns, marks), values);
  db.query("DELETE FROM joint_work WHERE trial_id = $1", {trial_id});
  if (summary.contains("work_by_joint"))
    for (const auto& [joint, w] : summary["work_by_joint"].items())
      db.query("INSERT INTO joint_work (trial_id, joint, positive_j, negative_j, net_j, absolute_j) VALUES ($1, $2, $3, $4, $5, $6)",
               {trial_id, joint, w.value("positive_j", 0.0), w.value("negative_j", 0.0), w.value("net_j", 0.0), w.value("absolute_j", 0.0)});
  insert_diagnostics(db, trial_id, summary.contains("diagnostics") ? summary["diagnostics"] : nlohmann::json());
  db.query("UPDATE trials SET status = 'done', error = NULL, wall_s = $1, finished_utc = $2 WHERE id = $3",
           {wall_s, utc_now_iso8601(), trial_id});
  tx.commit();
}

void Catalog::fail_trial(std::int64_t trial_id, const std::string& error, double wall_s) {
  SqlDatabase& db = *db_;
  Transaction tx(db);
  db.query("DELETE FROM results WHERE trial_id = $1", {trial_id});
  db.query("DELETE FROM joint_work WHERE trial_id = $1", {trial_id});
  db.query("UPDATE trials SET status = 'failed', error = $1, wall_s = $2, finished_utc = $3 WHERE id = $4",
           {error, wall_s, utc_now_iso8601(), trial_id});
  tx.commit();
}

void Catalog::release(std::int64_t trial_id) {
  db_->query("UPDATE trials SET status = 'pending', claimed_by = NULL, claimed_utc = NULL, claimed_at_s = NULL WHERE id = $1 AND status = 'running'",
             {trial_id});
}

std::vector<CatalogTrial> Catalog::trials(const std::optional<std::string>& shard) {
  const SqlResult r = shard ? db_->query(fmt::format("SELECT {} FROM trials WHERE shard = $1 ORDER BY id", kTrialColumns), {*shard})
                            : db_->query(fmt::format("SELECT {} FROM trials ORDER BY id", kTrialColumns));
  std::vector<CatalogTrial> out;
  out.reserve(r.rows.size());
  for (const auto& row : r.rows) out.push_back(trial_from_row(row));
  return out;
}

Catalog::Counts Catalog::counts(const std::optional<std::string>& shard) {
  const SqlResult r = shard ? db_->query("SELECT status, COUNT(*) FROM trials WHERE shard = $1 GROUP BY status", {*shard})
                            : db_->query("SELECT status, COUNT(*) FROM trials GROUP BY status");
  Counts c;
  for (const auto& row : r.rows) {
    const std::string s = sql_text(row[0]);
    const int n = static_cast<int>(sql_number(row[1]));
    if (s == "pending") c.pending = n;
    if (s == "running") c.running = n;
    if (s == "done") c.done = n;
    if (s == "failed") c.failed = n;
  }
  return c;
}

namespace {

nlohmann::json distribution(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {{"n", 0}};
  std::sort(v.begin(), v.end());
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  const std::size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return {{"n", n}, {"mean", mean}, {"sd", sd}, {"min", v.front()}, {"median", median}, {"max", v.back()}};
}

const std::vector<std::pair<std::string, std::string>>& summary_figures() {
  static const std::vector<std::pair<std::string, std::string>> f = {
      {"marker_rms_m", "m"},
      {"mean_vertical_grf_over_weight", "BW"},
      {"peak_vertical_grf_over_weight", "BW"},
      {"residual_force_rms_n", "N"},
      {"residual_torque_rms_nm", "N m"},
      {"total_positive_work_j_per_kg", "J/kg"},
      {"total_positive_work_j", "J"},
      {"total_negative_work_j", "J"},
      {"speed_m_s", "m/s"},
      {"analysis_seconds", "s"}};
  return f;
}

}  // namespace

nlohmann::json catalog_summary(Catalog& catalog) {
  const Catalog::Counts c = catalog.counts();
  nlohmann::json j;
  j["catalog"] = catalog.database().describe();
  j["schema_version"] = catalog.schema_version();
  j["trials"] = {{"total", c.total()}, {"pending", c.pending}, {"running", c.running}, {"done", c.done}, {"failed", c.failed}};
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& row :
       catalog.query("SELECT error, COUNT(*) AS n, MIN(path) AS example FROM trials WHERE status = 'failed' GROUP BY error ORDER BY n DESC, error")
           .rows)
    failures.push_back({{"error", sql_text(row[0])}, {"trials", static_cast<int>(sql_number(row[1]))}, {"example", sql_text(row[2])}});
  j["failures_by_error"] = failures;
  std::string columns;
  for (const auto& [name, unit] : summary_figures()) {
    if (!columns.empty()) columns += ", ";
    columns.append("r.").append(name);
  }
  const SqlResult rows =
      catalog.query("SELECT " + columns + " FROM results r JOIN trials t ON t.id = r.trial_id WHERE t.status = 'done'");
  nlohmann::json figures = nlohmann::json::object();
  for (std::size_t k = 0; k < summary_figures().size(); ++k) {
    std::vector<double> v;
    v.reserve(rows.rows.size());
    for (const auto& row : rows.rows) v.push_back(sql_number(row[k]));
    figures[summary_figures()[k].first] = distribution(std::move(v));
    figures[summary_figures()[k].first]["unit"] = summary_figures()[k].second;
  }
  j["figures"] = figures;
  nlohmann::json subjects = nlohmann::json::array();
  for (const auto& row : catalog
                             .query("SELECT COALESCE(t.subject, ''), COUNT(*), AVG(r.total_positive_work_j_per_kg) FROM trials t "
                                    "JOIN results r ON r.trial_id = t.id WHERE t.status = 'done' GROUP BY COALESCE(t.subject, '') "
                                    "ORDER BY 1")
                             .rows)
    subjects.push_back({{"subject", sql_text(row[0])},
                        {"trials", static_cast<int>(sql_number(row[1]))},
                        {"mean_positive_work_j_per_kg", sql_number(row[2])}});
  j["subjects"] = subjects;
  return j;
}

std::string catalog_summary_text(const nlohmann::json& j) {
  const nlohmann::json& t = j["trials"];
  std::string out = fmt::format("catalog {} (schema {})\n", j["catalog"].get<std::string>(), j["schema_version"].get<int>());
  out += fmt::format("trials: {} in all; {} done, {} failed, {} pending, {} running\n", t["total"].get<int>(), t["done"].get<int>(),
                     t["failed"].get<int>(), t["pending"].get<int>(), t["running"].get<int>());
  if (!j["failures_by_error"].empty()) {
    out += "failures by error:\n";
    for (const auto& f : j["failures_by_error"])
      out += fmt::format("  {:4d} × {} (e.g. {})\n", f["trials"].get<int>(), f["error"].get<std::string>(), f["example"].get<std::string>());
  }
  out += "figures of the done trials:        n       mean         sd        min     median        max\n";
  for (const auto& [name, d] : j["figures"].items()) {
    if (d["n"].get<int>() == 0) {
      out += fmt::format("  {:<32} {:>4}\n", name, 0);
      continue;
    }
    out += fmt::format("  {:<32} {:>4} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g} {}\n", name, d["n"].get<int>(), d["mean"].get<double>(),
                       d["sd"].get<double>(), d["min"].get<double>(), d["median"].get<double>(), d["max"].get<double>(),
                       d["unit"].get<std::string>());
  }
  if (!j["subjects"].empty()) {
    out += "positive work by subject (J/kg, mean over done trials):\n";
    for (const auto& s : j["subjects"])
      out += fmt::format("  {:<16} {:>4} trials  {:.4g}\n", s["subject"].get<std::string>().empty() ? "(none)" : s["subject"].get<std::string>(),
                         s["trials"].get<int>(), s["mean_positive_work_j_per_kg"].get<double>());
  }
  return out;
}

namespace {

// Inserts `row` (columns of `from`, all but those in `skip`, with `set` overriding) into `table`.
SqlResult insert_row(SqlDatabase& db, const std::string& table, const SqlResult& from, const std::vector<SqlValue>& row,
                     const std::set<std::string>& skip, const std::map<std::string, SqlValue>& set, const std::string& returning = {}) {
  std::string columns, marks;
  std::vector<SqlValue> values;
  for (std::size_t c = 0; c < from.columns.size(); ++c) {
    const std::string& name = from.columns[c];
    if (skip.count(name)) continue;
    const auto s = set.find(name);
    values.push_back(s != set.end() ? s->second : row[c]);
    if (!columns.empty()) columns += ", ";
    columns += name;
    marks += fmt::format("{}${}", marks.empty() ? "" : ", ", values.size());
  }
  std::string sql = fmt::format("INSERT INTO {} ({}) VALUES ({})", table, columns, marks);
  if (!returning.empty()) sql.append(" RETURNING ").append(returning);
  return db.query(sql, values);
}

std::size_t column_index(const SqlResult& r, const std::string& name) {
  for (std::size_t c = 0; c < r.columns.size(); ++c)
    if (r.columns[c] == name) return c;
  fail("the catalog has no column '{}' (an older schema?)", name);
}

int status_rank(const std::string& s) { return s == "done" ? 3 : s == "failed" ? 2 : s == "running" ? 1 : 0; }

}  // namespace

int merge_catalogs(const std::vector<std::string>& inputs, const std::string& output) {
  if (is_postgres_url(output)) fail("hdm catalog merge writes an SQLite catalog; {} is a PostgreSQL URL", output);
  for (const std::string& in : inputs) {
    if (is_postgres_url(in)) fail("hdm catalog merge reads SQLite catalogs; {} is a PostgreSQL URL (it needs no merging)", in);
    if (!std::filesystem::is_regular_file(in)) fail("no catalog file {} (give the catalog.sqlite of each shard)", in);
  }
  Catalog out(output);
  SqlDatabase& db = out.database();
  Transaction tx(db);
  for (const std::string& in : inputs) {
    Catalog source(in);  // upgraded to this schema when older
    SqlDatabase& src = source.database();
    std::map<std::int64_t, std::int64_t> run_ids;
    const SqlResult runs = src.query("SELECT * FROM runs ORDER BY id");
    for (const auto& row : runs.rows) {
      const SqlResult id = insert_row(db, "runs", runs, row, {"id"}, {}, "id");
      run_ids[std::get<std::int64_t>(row[column_index(runs, "id")])] = std::get<std::int64_t>(id.rows.at(0).at(0));
    }
    const SqlResult trials = src.query("SELECT * FROM trials ORDER BY id");
    const std::size_t c_id = column_index(trials, "id"), c_path = column_index(trials, "path"), c_status = column_index(trials, "status"),
                      c_finished = column_index(trials, "finished_utc"), c_run = column_index(trials, "run_id");
    for (const auto& row : trials.rows) {
      const SqlResult have = db.query("SELECT id, status, finished_utc FROM trials WHERE path = $1", {row[c_path]});
      if (!have.rows.empty()) {
        const auto& h = have.rows[0];
        const int rank_new = status_rank(sql_text(row[c_status])), rank_old = status_rank(sql_text(h[1]));
        const bool take = rank_new > rank_old || (rank_new == rank_old && sql_text(row[c_finished]) > sql_text(h[2]));
        if (!take) continue;
        db.query("DELETE FROM trials WHERE id = $1", {h[0]});
      }
      std::map<std::string, SqlValue> set;
      if (const auto* r = std::get_if<std::int64_t>(&row[c_run])) set["run_id"] = run_ids.count(*r) ? SqlValue(run_ids[*r]) : SqlValue();
      const std::int64_t new_id = std::get<std::int64_t>(insert_row(db, "trials", trials, row, {"id"}, set, "id").rows.at(0).at(0));
      const SqlValue old_id = row[c_id];
      for (const char* table : {"results", "joint_work", "diagnostics"}) {
        const SqlResult rows = src.query(fmt::format("SELECT * FROM {} WHERE trial_id = $1", table), {old_id});
        for (const auto& r : rows.rows) insert_row(db, table, rows, r, {}, {{"trial_id", new_id}});
      }
    }
  }
  tx.commit();
  return out.counts().total();
}

std::string catalog_url_for(const std::string& out_or_url) {
  namespace fs = std::filesystem;
  if (is_postgres_url(out_or_url) || out_or_url.rfind("sqlite:", 0) == 0) return out_or_url;
  if (fs::is_directory(out_or_url)) {
    // A batch against PostgreSQL leaves the URL in OUT/catalog.url.
    std::ifstream url_file(fs::path(out_or_url) / "catalog.url");
    std::string url;
    if (url_file && std::getline(url_file, url) && !url.empty()) return url;
    const fs::path p = fs::path(out_or_url) / "catalog.sqlite";
    if (!fs::exists(p)) fail("{} holds no catalog (catalog.sqlite or catalog.url); is it an hdm batch output folder?", out_or_url);
    return p.string();
  }
  if (!fs::exists(out_or_url)) fail("no catalog {}: give an hdm batch output folder, a catalog.sqlite file or a postgresql:// URL", out_or_url);
  return out_or_url;
}

std::string sql_result_csv(const SqlResult& r) {
  auto field = [](const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q(1, '"');
    for (char c : s) {
      if (c == '"') q += '"';
      q += c;
    }
    q += '"';
    return q;
  };
  std::string out;
  for (std::size_t c = 0; c < r.columns.size(); ++c) {
    if (c) out += ',';
    out += field(r.columns[c]);
  }
  out += "\n";
  for (const auto& row : r.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::string v = sql_text(row[c]);
      if (const auto* d = std::get_if<double>(&row[c])) v = fmt::format("{:.17g}", *d);
      if (c) out += ',';
      out += field(v);
    }
    out += "\n";
  }
  return out;
}

nlohmann::json sql_result_json(const SqlResult& r) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& row : r.rows) {
    nlohmann::json o = nlohmann::json::object();
    for (std::size_t c = 0; c < row.size(); ++c) {
      const SqlValue& v = row[c];
      if (std::holds_alternative<std::monostate>(v)) o[r.columns[c]] = nullptr;
      else if (const auto* n = std::get_if<std::int64_t>(&v)) o[r.columns[c]] = *n;
      else if (const auto* d = std::get_if<double>(&v)) o[r.columns[c]] = *d;
      else o[r.columns[c]] = std::get<std::string>(v);
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace hdm
