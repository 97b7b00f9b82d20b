#include "hdm/batch/batch.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "hdm/batch/catalog.h"
#include "hdm/core/error.h"
#include "hdm/core/input_file.h"
#include "hdm/core/output_folder.h"
#include "hdm/core/sha256.h"
#include "hdm/core/version.h"
#include "hdm/io/axes.h"
#include "hdm/io/text_fields.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/analysis.h"
#include "hdm/pipeline/analysis_output.h"
#include "hdm/pipeline/stages.h"

namespace fs = std::filesystem;

namespace hdm {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// One CSV line's fields, with RFC 4180 quotes ("a,b" and "" inside quotes).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  for (std::string& f : out) f = std::string(trim_view(f));
  return out;
}

// The lines of a small CSV file (comments with '#' and blank lines dropped), each with its number.
std::vector<std::pair<int, std::string>> csv_lines(const std::string& path) {
  std::istringstream in(read_input_file(path));
  std::vector<std::pair<int, std::string>> lines;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line = line.substr(3);  // a spreadsheet's byte-order mark
    const std::string_view t = trim_view(line);
    if (t.empty() || t[0] == '#') continue;
    lines.emplace_back(n, line);
  }
  return lines;
}

std::optional<double> parse_mass(const std::string& text, const std::string& where) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double m = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(m) || m < 10.0 || m > 400.0)
    fail("{}: mass_kg '{}' is not a body mass in kg (10 to 400); leave it empty to use the trial's record or the fitted volumes", where,
         text);
  return m;
}

std::string absolute_from(const fs::path& base, const std::string& p) {
  if (p.empty()) return {};
  const fs::path q(p);
  return fs::weakly_canonical(q.is_absolute() ? q : base / q).string();
}

bool is_static_name(const std::string& name) {
  const std::string l = lower(name);
  return l.find("static") != std::string::npos || l.find("calib") != std::string::npos;
}

bool is_scanned_extension(const fs::path& p) {
  const std::string e = lower(p.extension().string());
  return e == ".c3d" || e == ".trc";
}

}  // namespace

BatchInput read_batch_manifest(const std::string& path) {
  BatchInput in;
  in.source = path;
  const fs::path base = fs::absolute(fs::path(path)).parent_path();
  in.base_dir = base.string();
  const auto lines = csv_lines(path);
  if (lines.empty()) fail("{} is empty: a batch manifest starts with the header path,subject,mass_kg,static,markerset,support,options", path);
  const std::vector<std::string> header = csv_fields(lines[0].second);
  static const std::vector<std::string> known = {"path", "subject", "mass_kg", "static", "markerset", "support", "options"};
  std::map<std::string, std::size_t> col;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string h = lower(header[c]);
    if (std::find(known.begin(), known.end(), h) == known.end())
      fail("{} line {}: unknown column '{}'; a manifest's columns are path,subject,mass_kg,static,markerset,support,options", path,
           lines[0].first, header[c]);
    if (col.count(h)) fail("{} line {}: column '{}' given twice", path, lines[0].first, h);
    col[h] = c;
  }
  if (!col.count("path")) fail("{} line {}: no 'path' column; the header is path,subject,mass_kg,static,markerset,support,options", path, lines[0].first);
  std::set<std::string> seen;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const std::string where = fmt::format("{} line {}", path, lines[k].first);
    const std::vector<std::string> f = csv_fields(lines[k].second);
    if (f.size() > header.size()) fail("{}: {} fields, but the header has {} columns (quote a field that holds a comma)", where, f.size(), header.size());
    auto get = [&](const char* name) { return col.count(name) && col[name] < f.size() ? f[col[name]] : std::string(); };
    BatchTrial t;
    t.where = where;
    if (get("path").empty()) fail("{}: the path is empty", where);
    t.path = absolute_from(base, get("path"));
    t.subject = get("subject");
    t.mass_kg = parse_mass(get("mass_kg"), where);
    t.static_path = absolute_from(base, get("static"));
    t.markerset = get("markerset");
    t.support = get("support");
    if (!t.support.empty() && t.support != "distributed" && t.support != "contact" && t.support != "residual")
      fail("{}: support '{}' is none of distributed, contact, residual", where, t.support);
    t.options = get("options");
    if (!fs::exists(t.path)) fail("{}: no trial file {} (a relative path is relative to the manifest's folder)", where, t.path);
    if (!t.static_path.empty() && !fs::exists(t.static_path)) fail("{}: no static trial file {}", where, t.static_path);
    if (!seen.insert(t.path).second) fail("{}: the trial {} is listed twice", where, t.path);
    in.trials.push_back(std::move(t));
  }
  if (in.trials.empty()) fail("{} lists no trials (only its header)", path);
  return in;
}

BatchInput scan_batch_folder(const std::string& dir) {
  BatchInput in;
  in.source = dir;
  const fs::path base = fs::absolute(fs::path(dir));
  in.base_dir = base.string();
  struct SubjectRow {
    std::optional<double> mass_kg;
    std::string static_path, markerset;
  };
  std::map<std::string, SubjectRow> subjects;
  const fs::path subjects_csv = base / "subjects.csv";
  if (fs::exists(subjects_csv)) {
    const auto lines = csv_lines(subjects_csv.string());
    if (lines.empty()) fail("{} is empty; its header is subject,mass_kg,static[,markerset]", subjects_csv.string());
    const auto header = csv_fields(lines[0].second);
    std::map<std::string, std::size_t> col;
    for (std::size_t c = 0; c < header.size(); ++c) col[lower(header[c])] = c;
    if (!col.count("subject")) fail("{} line {}: no 'subject' column; the header is subject,mass_kg,static[,markerset]", subjects_csv.string(), lines[0].first);
    for (std::size_t k = 1; k < lines.size(); ++k) {
      const std::string where = fmt::format("{} line {}", subjects_csv.string(), lines[k].first);
      const auto f = csv_fields(lines[k].second);
      auto get = [&](const char* name) { return col.count(name) && col[name] < f.size() ? f[col[name]] : std::string(); };
      SubjectRow row;
      row.mass_kg = parse_mass(get("mass_kg"), where);
      row.static_path = absolute_from(base, get("static"));
      if (!row.static_path.empty() && !fs::exists(row.static_path)) fail("{}: no static trial file {}", where, row.static_path);
      row.markerset = get("markerset");
      subjects[get("subject")] = row;
    }
  }
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(base, fs::directory_options::skip_permission_denied, ec), end; it != end; it.increment(ec)) {
    if (ec) break;
    if (it->is_regular_file() && is_scanned_extension(it->path())) files.push_back(it->path());
  }
  if (ec) fail("cannot scan {}: {}", dir, ec.message());
  std::sort(files.begin(), files.end());
  auto subject_of = [&](const fs::path& p) {
    const fs::path rel = fs::relative(p, base);
    if (rel.has_parent_path() && !rel.parent_path().empty()) return rel.parent_path().filename().string();
    const std::string stem = p.stem().string();
    const std::size_t cut = stem.find_first_of("_-");
    return cut == std::string::npos || cut == 0 ? stem : stem.substr(0, cut);
  };
  // Static trials by (folder, subject).
  std::map<std::pair<std::string, std::string>, std::string> statics;
  for (const fs::path& p : files)
    if (is_static_name(p.filename().string())) statics.emplace(std::make_pair(p.parent_path().string(), subject_of(p)), p.string());
  for (const fs::path& p : files) {
    if (is_static_name(p.filename().string())) continue;
    BatchTrial t;
    t.path = p.string();
    t.where = dir;
    t.subject = subject_of(p);
    const auto s = statics.find({p.parent_path().string(), t.subject});
    if (s != statics.end()) t.static_path = s->second;
    if (const auto row = subjects.find(t.subject); row != subjects.end()) {
      t.mass_kg = row->second.mass_kg;
      if (!row->second.static_path.empty()) t.static_path = row->second.static_path;
      t.markerset = row->second.markerset;
    }
    in.trials.push_back(std::move(t));
  }
  if (in.trials.empty()) fail("{} holds no .c3d or .trc trial (static trials, named *static* or *calib*, are not analysed alone)", dir);
  return in;
}

BatchInput read_batch_input(const std::string& manifest_or_dir) {
  if (fs::is_directory(manifest_or_dir)) return scan_batch_folder(manifest_or_dir);
  if (!fs::exists(manifest_or_dir)) fail("no manifest or folder {}", manifest_or_dir);
  return read_batch_manifest(manifest_or_dir);
}

std::pair<int, int> parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  int i = -1, k = 0;
  if (slash != std::string::npos) {
    try {
      std::size_t a = 0, b = 0;
      i = std::stoi(text.substr(0, slash), &a);
      k = std::stoi(text.substr(slash + 1), &b);
      if (a != slash || b != text.size() - slash - 1) k = 0;
    } catch (const std::exception&) {
      k = 0;
    }
  }
  if (k < 1 || i < 0 || i >= k) fail("--shard '{}' is not i/K with 0 <= i < K (Slurm's array task i of K: --shard $SLURM_ARRAY_TASK_ID/K)", text);
  return {i, k};
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "localhost";
  return buf;
}

namespace {

// A trial's settings: the batch's, with its manifest row's on top.
struct TrialSettings {
  Params params;
  ReadOptions read;
  AnalysisOptions analysis;
  std::string support;
  bool accept_poor = false;
};

TrialSettings trial_settings(const BatchTrial& t, const BatchOptions& o) {
  TrialSettings s;
  s.params = o.params;
  s.support = t.support.empty() ? o.support : t.support;
  s.accept_poor = o.accept_poor;
  std::istringstream words(t.options);
  std::string word;
  bool flight_filter_set = false;
  while (words >> word) {
    const std::size_t eq = word.find('=');
    if (eq == std::string::npos || eq == 0)
      fail("{}: option '{}' is not KEY=VALUE (a parameter key as --set takes it, or filter_hz, flight_filter_hz, up, markers, height_m, replay, accept_poor)",
           t.where, word);
    const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
    auto number = [&] {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !std::isfinite(v)) fail("{}: option {} needs a number, not '{}'", t.where, key, value);
      return v;
    };
    auto boolean = [&] {
      if (value == "true" || value == "1" || value == "yes") return true;
      if (value == "false" || value == "0" || value == "no") return false;
      fail("{}: option {} is true or false, not '{}'", t.where, key, value);
    };
    if (key == "filter_hz") {
      s.analysis.dynamics.filter_hz = number();
      if (s.analysis.dynamics.filter_hz < 0) fail("{}: filter_hz must be 0 (off) or a frequency in Hz", t.where);
      if (!flight_filter_set) s.analysis.dynamics.flight_filter_hz = s.analysis.dynamics.filter_hz;  // alone: every motion's
    } else if (key == "flight_filter_hz") {
      s.analysis.dynamics.flight_filter_hz = number();
      flight_filter_set = true;
      if (s.analysis.dynamics.flight_filter_hz < 0) fail("{}: flight_filter_hz must be 0 (off) or a frequency in Hz", t.where);
    } else if (key == "up") {
      s.read.up = parse_up_axis(value);
    } else if (key == "markers") {
      std::string m;
      std::istringstream list(value);
      while (std::getline(list, m, ',')) s.analysis.fit.markers.push_back(m);
    } else if (key == "height_m") {
      s.analysis.calibration.height_m = number();
    } else if (key == "replay") {
      s.analysis.dynamics.replay = boolean();
    } else if (key == "accept_poor") {
      s.accept_poor = boolean();
    } else {
      try {
        apply_param_override(s.params, word);
      } catch (const Error& e) {
        fail("{}: option '{}': {}", t.where, word, e.what());
      }
    }
  }
  return s;
}

// What the result depends on: everything but the input bytes and the version, hashed.
std::string options_key(const BatchTrial& t, const TrialSettings& s, const BatchOptions& o, const std::string& model_sha) {
  const std::string text = fmt::format("params:{}\nmodel:{}\nmodel_sha256:{}\nstatic:{}\nmass:{}\nmarkerset:{}\nsupport:{}\noptions:{}\naccept_poor:{}\n",
                                       format_params(s.params), o.model_path, model_sha, t.static_path,
                                       t.mass_kg ? fmt::format("{}", *t.mass_kg) : std::string(), t.markerset, s.support, t.options,
                                       s.accept_poor);
  return sha256_hex(text);
}

std::string input_sha256(const BatchTrial& t) {
  std::string both = sha256_file(t.path);
  if (!t.static_path.empty()) both = sha256_hex(both + sha256_file(t.static_path));
  return both;
}

// OUT/trials/<the trial's path below the base folder, without its extension>; a trial outside the
// base folder goes to OUT/trials/<its folder's name>/<its name>; names that collide keep their extension.
std::vector<std::string> output_dirs(const BatchInput& in, const std::string& out) {
  std::vector<std::string> names;
  std::map<std::string, int> uses;
  for (const BatchTrial& t : in.trials) {
    fs::path rel = fs::path(t.path).lexically_relative(in.base_dir);
    if (rel.empty() || *rel.begin() == "..") rel = fs::path(t.path).parent_path().filename() / fs::path(t.path).filename();
    names.push_back((rel.parent_path() / rel.stem()).string());
    ++uses[names.back()];
  }
  std::vector<std::string> dirs;
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::string name = names[k];
    if (uses[name] > 1) {
      const fs::path p(in.trials[k].path);
      name += "_" + lower(p.extension().string().substr(1));
    }
    dirs.push_back((fs::absolute(fs::path(out)) / "trials" / name).lexically_normal().string());
  }
  return dirs;
}

struct TimedOut : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One trial, as hdm analyze runs it: read, choose the marker set, analyse, check the quality gate,
// write the folder whole. Returns summary.json.
nlohmann::json analyze_one(const BatchTrial& t, const TrialSettings& s, const BatchOptions& o, const std::string& out_dir, double timeout_s) {
  OutputFolder out(out_dir, {t.path, t.static_path, o.model_path, t.markerset}, o.command_line);
  const Trial trial = read_trial(t.path, s.read);
  Trial still;
  if (!t.static_path.empty()) still = read_trial(t.static_path, s.read);
  AnalysisOptions ao = s.analysis;
  ao.calibrate = o.model_path.empty();
  ao.calibration.mass_kg = t.mass_kg;
  if (o.jobs > 1) ao.calibration.threads = 1;  // the workers fill the cores already
  ao.dynamics.id.support = choose_support(s.support, false);
  ModelSpec spec = o.model_path.empty() ? default_model_spec() : read_model_file(o.model_path);
  if (!ao.calibrate && t.mass_kg) spec.subject.mass_kg = *t.mass_kg;
  std::string markerset;
  if (!t.markerset.empty())
    apply_markerset(spec, load_markerset(t.markerset));
  else
    markerset = choose_trial_markerset(spec, o.model_path, trial, s.params).describe();
  const auto t0 = Clock::now();
  auto progress = [&](const std::string& stage, int, int) {
    if (timeout_s > 0 && since(t0) > timeout_s)
      throw TimedOut(fmt::format("timed out after {:.0f} s (--timeout-s {:g}) in {}", since(t0), timeout_s, stage));
  };
  AnalysisResult r = analyze_trial(spec, trial, t.static_path.empty() ? nullptr : &still, s.params, ao, progress);
  r.markerset = markerset;
  if (!r.quality.passed()) {
    if (!s.accept_poor)
      fail("the result fails the quality gate, so nothing was written:\n{}(the limits are the [quality] parameters; accept_poor=true in "
           "the options, or --accept-poor, keeps it, marked as poor)",
           quality_text(r.quality));
    r.quality.accepted_poor = true;
  }
  const AnalysisContext context{t.path, t.static_path, o.command_line};
  write_analysis(out, r, s.params, context);
  out.commit();
  return analysis_summary(r, context);
}

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

BatchResult run_batch(const BatchInput& input, const BatchOptions& o, const std::function<void(const BatchProgress&)>& progress) {
  const auto t_start = Clock::now();
  if (o.jobs < 1) fail("--jobs {} must be at least 1", o.jobs);
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) fail("shard {}/{} is out of range", o.shard_index, o.shard_count);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !fs::is_directory(o.out)) fail("cannot make the batch output folder {}: {}", o.out, ec ? ec.message() : "not a folder");
  const std::string url = o.catalog.empty() ? (fs::path(o.out) / "catalog.sqlite").string() : o.catalog;
  if (is_postgres_url(url)) {
    // hdm catalog query OUT finds the shared catalog from here.
    std::ofstream(fs::path(o.out) / "catalog.url") << url << "\n";
  }
  const std::string shard = o.shard_count > 1 ? fmt::format("{}/{}", o.shard_index, o.shard_count) : std::string();
  const std::string host = host_name();
  const std::string model_sha = o.model_path.empty() ? std::string() : sha256_file(o.model_path);

  // This shard's trials, with what their results depend on. A row whose options are bad fails here,
  // recorded as the trial's failure rather than stopping the batch.
  const std::vector<std::string> dirs = output_dirs(input, o.out);
  struct Planned {
    const BatchTrial* trial;
    std::optional<TrialSettings> settings;
    std::string error;
  };
  std::map<std::string, Planned> plan;
  std::vector<CatalogEntry> entries;
  for (std::size_t k = 0; k < input.trials.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(o.shard_count)) != o.shard_index) continue;
    const BatchTrial& t = input.trials[k];
    Planned p{&t, std::nullopt, {}};
    CatalogEntry e;
    e.path = t.path;
    e.subject = t.subject;
    e.mass_kg = t.mass_kg;
    e.static_path = t.static_path;
    e.markerset = t.markerset;
    e.options = t.options;
    e.hdm_version = version();
    e.shard = shard;
    e.output_dir = dirs[k];
    try {
      p.settings = trial_settings(t, o);
      e.support = p.settings->support;
      e.options_key = options_key(t, *p.settings, o, model_sha);
    } catch (const Error& err) {
      p.error = err.what();
      e.support = t.support.empty() ? o.support : t.support;
      e.options_key = "invalid:" + sha256_hex(p.error);
    }
    std::error_code size_error;
    e.input_bytes = static_cast<std::int64_t>(fs::file_size(t.path, size_error));
    if (!t.static_path.empty()) e.input_bytes += static_cast<std::int64_t>(fs::file_size(t.static_path, size_error));
    try {
      e.input_sha256 = input_sha256(t);
    } catch (const Error& err) {
      if (p.error.empty()) p.error = err.what();
      e.input_sha256 = "unreadable";
    }
    entries.push_back(std::move(e));
    plan.emplace(t.path, std::move(p));
  }

  Catalog catalog(url);
  CatalogRunInfo info;
  info.hdm_version = version();
  info.parameters = format_params(o.params);
  info.params_sha256 = sha256_hex(info.parameters);
  info.host = host;
  info.pid = getpid();
  info.command = o.command_line;
  info.source = input.source;
  info.shard = shard;
  info.jobs = o.jobs;
  const std::int64_t run_id = catalog.begin_run(info);
  const CatalogRegistration reg = catalog.register_trials(entries, host, o.stale_after_s, o.retry_failed);

  BatchResult result;
  result.catalog = catalog.database().describe();
  result.shard = shard;
  result.total = static_cast<int>(entries.size());
  result.recovered = reg.recovered;
  {
    const Catalog::Counts c = catalog.counts(shard);
    result.skipped = c.done;
    if (!o.retry_failed) result.skipped += c.failed;
  }
  std::mutex mutex;  // result, the progress callback
  BatchProgress state;
  state.total = result.total;
  state.skipped = result.skipped;
  auto report = [&](const std::string& last) {  // under `mutex`
    state.elapsed_s = since(t_start);
    const int finished = state.done + state.failed;
    state.rate_per_s = state.elapsed_s > 0 ? finished / state.elapsed_s : 0.0;
    const int left = state.total - state.skipped - finished;
    state.eta_s = state.rate_per_s > 0 ? left / state.rate_per_s : 0.0;
    if (!last.empty()) state.last = last;
    if (progress) progress(state);
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    report({});
  }

  std::atomic<bool> batch_error{false};
  std::string batch_error_text;
  auto worker = [&](int w) {
    try {
      Catalog db(url);  // a connection per worker
      const std::string me = fmt::format("{}:{}:{}", host, getpid(), w);
      for (;;) {
        if (batch_error) return;
        auto tc = Clock::now();
        const std::optional<CatalogTrial> claimed = db.claim(shard, run_id, me);
        double catalog_s = since(tc);
        if (!claimed) return;
        const auto p = plan.find(claimed->entry.path);
        if (p == plan.end()) {
          // Another batch's trial in a shared catalog (one catalog per archive): given back, and this
          // worker stops rather than claim it again.
          db.release(claimed->id);
          return;
        }
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++state.running;
          report({});
        }
        const auto t0 = Clock::now();
        std::string error;
        nlohmann::json summary;
        if (!p->second.error.empty()) {
          error = p->second.error;
        } else {
          try {
            summary = analyze_one(*p->second.trial, *p->second.settings, o, claimed->entry.output_dir, o.timeout_s);
          } catch (const std::exception& e) {
            error = e.what();
            if (error.empty()) error = "unknown error";
          }
        }
        const double wall = since(t0);
        tc = Clock::now();
        if (error.empty())
          db.finish(claimed->id, summary, wall);
        else
          db.fail_trial(claimed->id, error, wall);
        catalog_s += since(tc);
        std::lock_guard<std::mutex> lock(mutex);
        --state.running;
        (error.empty() ? state.done : state.failed) += 1;
        result.trial_seconds += wall;
        result.catalog_seconds += catalog_s;
        result.outcomes.push_back({claimed->entry.path, error.empty() ? "done" : "failed", error, wall});
        report(fmt::format("{} {}", fs::path(claimed->entry.path).filename().string(), error.empty() ? "done" : "FAILED"));
      }
    } catch (const std::exception& e) {
      // The catalog itself failed: stop every worker, say why.
      std::lock_guard<std::mutex> lock(mutex);
      if (!batch_error.exchange(true)) batch_error_text = e.what();
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < o.jobs; ++w) threads.emplace_back(worker, w);
  worker(0);
  for (std::thread& t : threads) t.join();
  result.done = state.done;
  result.failed = state.failed;
  result.wall_s = since(t_start);
  result.peak_rss_kb = peak_rss_kb();
  catalog.end_run(run_id, result.done, result.failed, result.wall_s);
  if (batch_error) fail("the batch stopped: {}", batch_error_text);
  return result;
}

}  // namespace hdm
