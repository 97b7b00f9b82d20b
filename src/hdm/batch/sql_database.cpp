#include "hdm/batch/sql_database.h"

#include <libpq-fe.h>
#include <sqlite3.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <limits>
#include <string_view>

#include "hdm/core/error.h"

namespace hdm {
namespace {

std::string first_line(const std::string& sql) {
  std::size_t start = sql.find_first_not_of(" \n\t");
  if (start == std::string::npos) return {};
  const std::size_t end = sql.find('\n', start);
  std::string line = sql.substr(start, end == std::string::npos ? std::string::npos : end - start);
  if (line.size() > 120) line = line.substr(0, 117) + "...";
  return line;
}

// $N → ?N outside quoted text and identifiers (SQLite binds ?NNN by index; $1 would be a name).
std::string sqlite_placeholders(const std::string& sql) {
  std::string out;
  out.reserve(sql.size());
  char quote = 0;
  for (std::size_t i = 0; i < sql.size(); ++i) {
    const char c = sql[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '$' && i + 1 < sql.size() && std::isdigit(static_cast<unsigned char>(sql[i + 1]))) {
      out += '?';
      continue;
    }
    out += c;
  }
  return out;
}

class SqliteDatabase final : public SqlDatabase {
 public:
  explicit SqliteDatabase(std::string path) : path_(std::move(path)) {
    const int rc = sqlite3_open_v2(path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
    if (rc != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      db_ = nullptr;
      fail("cannot open the SQLite catalog {}: {} (check that its folder exists and can be written)", path_, why);
    }
    // Many threads and processes may write: wait for the lock rather than fail, and keep a
    // write-ahead log so that readers never block the writer and a killed writer loses nothing committed.
    sqlite3_busy_timeout(db_, 120000);
    exec_script("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;");
  }
  ~SqliteDatabase() override { sqlite3_close(db_); }
  SqliteDatabase(const SqliteDatabase&) = delete;
  SqliteDatabase& operator=(const SqliteDatabase&) = delete;

  [[nodiscard]] SqlDialect dialect() const override { return SqlDialect::kSqlite; }
  [[nodiscard]] std::string describe() const override { return path_; }

  SqlResult query(const std::string& sql, const std::vector<SqlValue>& params) override {
    sqlite3_stmt* stmt = nullptr;
    const std::string text = sqlite_placeholders(sql);
    if (sqlite3_prepare_v2(db_, text.c_str(), static_cast<int>(text.size()), &stmt, nullptr) != SQLITE_OK)
      fail("catalog {}: {} in '{}'", path_, sqlite3_errmsg(db_), first_line(sql));
    struct Finalize {
      sqlite3_stmt* s;
      ~Finalize() { sqlite3_finalize(s); }
    } finalize{stmt};
    for (std::size_t i = 0; i < params.size(); ++i) {
      const int k = static_cast<int>(i) + 1;
      int rc = SQLITE_OK;
      if (std::holds_alternative<std::monostate>(params[i])) rc = sqlite3_bind_null(stmt, k);
      else if (const auto* n = std::get_if<std::int64_t>(&params[i])) rc = sqlite3_bind_int64(stmt, k, *n);
      else if (const auto* d = std::get_if<double>(&params[i])) rc = std::isfinite(*d) ? sqlite3_bind_double(stmt, k, *d) : sqlite3_bind_null(stmt, k);
      else {
        const std::string& s = std::get<std::string>(params[i]);
        rc = sqlite3_bind_text(stmt, k, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
      }
      if (rc != SQLITE_OK) fail("catalog {}: cannot bind parameter {} of '{}': {}", path_, k, first_line(sql), sqlite3_errmsg(db_));
    }
    SqlResult out;
    const int n = sqlite3_column_count(stmt);
    for (int c = 0; c < n; ++c) out.columns.emplace_back(sqlite3_column_name(stmt, c));
    for (;;) {
      const int rc = sqlite3_step(stmt);
      if (rc == SQLITE_DONE) break;
      if (rc != SQLITE_ROW) fail("catalog {}: {} in '{}'", path_, sqlite3_errmsg(db_), first_line(sql));
      std::vector<SqlValue> row;
      row.reserve(n);
      for (int c = 0; c < n; ++c) {
        switch (sqlite3_column_type(stmt, c)) {
          case SQLITE_INTEGER: row.emplace_back(static_cast<std::int64_t>(sqlite3_column_int64(stmt, c))); break;
          case SQLITE_FLOAT: row.emplace_back(sqlite3_column_double(stmt, c)); break;
          case SQLITE_NULL: row.emplace_back(std::monostate{}); break;
          default: {
            const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt, c));
            row.emplace_back(std::string(p ? p : "", static_cast<std::size_t>(sqlite3_column_bytes(stmt, c))));
          }
        }
      }
      out.rows.push_back(std::move(row));
    }
    return out;
  }

  void exec_script(const std::string& sql) override {
    char* message = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string why = message ? message : sqlite3_errmsg(db_);
      sqlite3_free(message);
      fail("catalog {}: {} in '{}'", path_, why, first_line(sql));
    }
  }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

// libpq's message without its trailing newline.
std::string chomp(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The URL without a password, for messages.
std::string without_password(const std::string& url) {
  const std::size_t scheme = url.find("://");
  const std::size_t at = url.find('@');
  if (scheme == std::string::npos || at == std::string::npos) return url;
  const std::size_t colon = url.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon) + ":***" + url.substr(at);
}

class PostgresDatabase final : public SqlDatabase {
 public:
  explicit PostgresDatabase(const std::string& url) : name_(without_password(url)) {
    conn_ = PQconnectdb(url.c_str());
    if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
      const std::string why = chomp(conn_ ? PQerrorMessage(conn_) : "out of memory");
      PQfinish(conn_);
      conn_ = nullptr;
      fail("cannot connect to the PostgreSQL catalog {}: {} (is the server running, and does the database exist?)", name_, why);
    }
    // "relation already exists, skipping" and the like are not the user's business.
    PQsetNoticeProcessor(conn_, [](void*, const char*) {}, nullptr);
  }
  ~PostgresDatabase() override { PQfinish(conn_); }
  PostgresDatabase(const PostgresDatabase&) = delete;
  PostgresDatabase& operator=(const PostgresDatabase&) = delete;

  [[nodiscard]] SqlDialect dialect() const override { return SqlDialect::kPostgres; }
  [[nodiscard]] std::string describe() const override { return name_; }

  SqlResult query(const std::string& sql, const std::vector<SqlValue>& params) override {
    std::vector<std::string> texts(params.size());
    std::vector<const char*> values(params.size(), nullptr);
    for (std::size_t i = 0; i < params.size(); ++i) {
      if (std::holds_alternative<std::monostate>(params[i])) continue;
      if (const auto* d = std::get_if<double>(&params[i]); d && !std::isfinite(*d)) continue;
      texts[i] = sql_text(params[i]);
      values[i] = texts[i].c_str();
    }
    PGresult* res = PQexecParams(conn_, sql.c_str(), static_cast<int>(params.size()), nullptr, values.data(), nullptr, nullptr, 0);
    struct Clear {
      PGresult* r;
      ~Clear() { PQclear(r); }
    } clear{res};
    const ExecStatusType status = PQresultStatus(res);
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) fail_with(res, sql);
    SqlResult out;
    const int n = PQnfields(res);
    for (int c = 0; c < n; ++c) out.columns.emplace_back(PQfname(res, c));
    const int rows = PQntuples(res);
    for (int r = 0; r < rows; ++r) {
      std::vector<SqlValue> row;
      row.reserve(n);
      for (int c = 0; c < n; ++c) {
        if (PQgetisnull(res, r, c)) {
          row.emplace_back(std::monostate{});
          continue;
        }
        const char* v = PQgetvalue(res, r, c);
        switch (PQftype(res, c)) {
          case 16: row.emplace_back(static_cast<std::int64_t>(v[0] == 't' ? 1 : 0)); break;  // bool
          case 20:
          case 21:
          case 23: row.emplace_back(static_cast<std::int64_t>(std::strtoll(v, nullptr, 10))); break;  // int8, int2, int4
          case 700:
          case 701:
          case 1700: row.emplace_back(std::strtod(v, nullptr)); break;  // float4, float8, numeric
          default: row.emplace_back(std::string(v, static_cast<std::size_t>(PQgetlength(res, r, c))));
        }
      }
      out.rows.push_back(std::move(row));
    }
    return out;
  }

  void exec_script(const std::string& sql) override {
    PGresult* res = PQexec(conn_, sql.c_str());
    struct Clear {
      PGresult* r;
      ~Clear() { PQclear(r); }
    } clear{res};
    const ExecStatusType status = PQresultStatus(res);
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) fail_with(res, sql);
  }

 private:
  [[noreturn]] void fail_with(PGresult* res, const std::string& sql) const {
    const std::string why = chomp(res ? PQresultErrorMessage(res) : PQerrorMessage(conn_));
    fail("catalog {}: {} in '{}'", name_, why, first_line(sql));
  }

  std::string name_;
  PGconn* conn_ = nullptr;
};

}  // namespace

bool is_postgres_url(const std::string& url) {
  return url.rfind("postgresql://", 0) == 0 || url.rfind("postgres://", 0) == 0;
}

std::unique_ptr<SqlDatabase> open_sql_database(const std::string& url) {
  if (is_postgres_url(url)) return std::make_unique<PostgresDatabase>(url);
  std::string path = url.rfind("sqlite:", 0) == 0 ? url.substr(7) : url;
  if (path.empty()) fail("an empty catalog path; give a file (catalog.sqlite) or a postgresql:// URL");
  return std::make_unique<SqliteDatabase>(path);
}

std::string sql_text(const SqlValue& v) {
  if (const auto* n = std::get_if<std::int64_t>(&v)) return std::to_string(*n);
  if (const auto* d = std::get_if<double>(&v)) return fmt::format("{}", *d);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return {};
}

double sql_number(const SqlValue& v) {
  if (const auto* n = std::get_if<std::int64_t>(&v)) return static_cast<double>(*n);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* s = std::get_if<std::string>(&v)) {
    char* end = nullptr;
    const double x = std::strtod(s->c_str(), &end);
    if (end != s->c_str() && *end == '\0') return x;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace hdm
