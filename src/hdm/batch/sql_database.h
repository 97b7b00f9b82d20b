#pragma once
// One SQL connection behind one interface, so that the batch catalog (catalog.h) is written once for
// both of its engines: SQLite (the embedded default, one file) and PostgreSQL (many machines writing
// at once). Statements take positional parameters written $1, $2, ... in both dialects.
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace hdm {

// A value in or out of a statement: NULL, an integer, a floating-point number or text.
using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string>;

struct SqlResult {
  std::vector<std::string> columns;
  std::vector<std::vector<SqlValue>> rows;
};

enum class SqlDialect { kSqlite, kPostgres };

class SqlDatabase {
 public:
  virtual ~SqlDatabase() = default;
  [[nodiscard]] virtual SqlDialect dialect() const = 0;
  // The connection as a user would name it (the file, or the URL without its password).
  [[nodiscard]] virtual std::string describe() const = 0;
  // Runs one statement with $1..$n bound to `params` and returns its rows (none for a statement that
  // returns none). Throws hdm::Error with the engine's message and the statement's first line.
  virtual SqlResult query(const std::string& sql, const std::vector<SqlValue>& params = {}) = 0;
  // Runs a script of statements separated by ';', without parameters.
  virtual void exec_script(const std::string& sql) = 0;
};

// Opens `url`: postgresql://… or postgres://… (libpq's connection URI), sqlite:PATH or a plain PATH
// (SQLite, the file made when absent). Throws hdm::Error naming the URL and the engine's message.
std::unique_ptr<SqlDatabase> open_sql_database(const std::string& url);

// True for a PostgreSQL URL.
bool is_postgres_url(const std::string& url);

// A value as text (NULL as ""), for CSV and messages.
std::string sql_text(const SqlValue& v);
// A value as a number (NULL, or text that is no number, as NaN).
double sql_number(const SqlValue& v);

}  // namespace hdm
