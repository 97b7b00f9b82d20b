// hdm catalog: the results catalog of hdm batch: query it with SQL, summarise it, merge SQLite shards
// (docs/batch.md).
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/batch/catalog.h"

namespace hdm::cli {
namespace {

// The rows as an aligned text table (long cells cut).
std::string text_table(const SqlResult& r) {
  std::vector<std::size_t> width(r.columns.size());
  auto cell = [](const SqlValue& v) {
    std::string s = std::holds_alternative<double>(v) ? fmt::format("{:.6g}", std::get<double>(v)) : sql_text(v);
    std::replace(s.begin(), s.end(), '\n', ' ');
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
  };
  for (std::size_t c = 0; c < r.columns.size(); ++c) width[c] = r.columns[c].size();
  for (const auto& row : r.rows)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], cell(row[c]).size());
  std::string out;
  for (std::size_t c = 0; c < r.columns.size(); ++c) out += fmt::format("{}{:<{}}", c ? "  " : "", r.columns[c], width[c]);
  out += "\n";
  for (const auto& row : r.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      const bool number = std::holds_alternative<double>(row[c]) || std::holds_alternative<std::int64_t>(row[c]);
      out += number ? fmt::format("{}{:>{}}", c ? "  " : "", cell(row[c]), width[c]) : fmt::format("{}{:<{}}", c ? "  " : "", cell(row[c]), width[c]);
    }
    out += "\n";
  }
  out += fmt::format("({} row{})\n", r.rows.size(), r.rows.size() == 1 ? "" : "s");
  return out;
}

}  // namespace

void register_catalog_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("catalog", "the results catalog of hdm batch: query, summary, merge (docs/batch.md)");
  cmd->require_subcommand(1);

  struct QueryOpts {
    std::string where, sql;
    bool csv = false, json = false;
  };
  auto q = std::make_shared<QueryOpts>();
  auto* query = cmd->add_subcommand(
      "query",
      "run SQL on the catalog (tables runs, trials, results, joint_work, diagnostics; docs/batch.md) and print the rows");
  query->add_option("OUT", q->where, "an hdm batch output folder, a catalog.sqlite file or a postgresql:// URL")->required();
  query->add_option("SQL", q->sql, "the statement, e.g. \"SELECT subject, AVG(total_positive_work_j_per_kg) FROM trials JOIN results ON "
                                   "results.trial_id = trials.id GROUP BY subject\"")
      ->required();
  auto* csv = query->add_flag("--csv", q->csv, "print CSV (a header row, then the rows)");
  query->add_flag("--json", q->json, "print a JSON list of row objects")->excludes(csv);
  query->callback([q] {
    Catalog catalog(catalog_url_for(q->where));
    const SqlResult r = catalog.query(q->sql);
    if (q->json)
      print_json(sql_result_json(r));
    else if (q->csv)
      fmt::print("{}", sql_result_csv(r));
    else
      fmt::print("{}", text_table(r));
  });

  struct SummaryOpts {
    std::string where;
    bool json = false;
  };
  auto s = std::make_shared<SummaryOpts>();
  auto* summary = cmd->add_subcommand(
      "summary", "counts by status, failures grouped by error, the distributions of the main figures and positive work by subject");
  summary->add_option("OUT", s->where, "an hdm batch output folder, a catalog.sqlite file or a postgresql:// URL")->required();
  summary->add_flag("--json", s->json, "print it as JSON");
  summary->callback([s] {
    Catalog catalog(catalog_url_for(s->where));
    const nlohmann::json j = catalog_summary(catalog);
    if (s->json)
      print_json(j);
    else
      fmt::print("{}", catalog_summary_text(j));
  });

  struct MergeOpts {
    std::vector<std::string> inputs;
    std::string out;
  };
  auto m = std::make_shared<MergeOpts>();
  auto* merge = cmd->add_subcommand("merge",
                                    "merge SQLite catalogs (the shards of a Slurm array) into one; a trial in several is taken where it "
                                    "last finished");
  merge->add_option("CATALOGS", m->inputs, "the SQLite catalogs (files)")->required()->check(CLI::ExistingFile);
  merge->add_option("-o,--out", m->out, "the merged catalog (SQLite; made, or merged into when it exists)")->required();
  merge->callback([m] {
    const int n = merge_catalogs(m->inputs, m->out);
    fmt::print("hdm catalog merge: {} catalogs into {} ({} trials)\n", m->inputs.size(), m->out, n);
  });
}

}  // namespace hdm::cli
