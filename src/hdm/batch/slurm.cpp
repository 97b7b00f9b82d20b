#include "hdm/batch/slurm.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstring>

#include "hdm/core/error.h"

namespace hdm {

std::string shell_quote(const std::string& word) {
  if (!word.empty() && std::all_of(word.begin(), word.end(), [](unsigned char c) { return std::isalnum(c) || std::strchr("/._-:=@+%,", c); }))
    return word;
  std::string q(1, '\'');
  for (char c : word) {
    if (c == '\'')
      q.append("'\\''");
    else
      q += c;
  }
  q += '\'';
  return q;
}

namespace {

bool valid_time(const std::string& t) {
  // minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS
  if (t.empty()) return false;
  return std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c) || c == ':' || c == '-'; }) && std::isdigit(static_cast<unsigned char>(t.front())) &&
         std::isdigit(static_cast<unsigned char>(t.back())) && std::count(t.begin(), t.end(), '-') <= 1 && std::count(t.begin(), t.end(), ':') <= 2;
}

std::string header(const SlurmOptions& o, const std::string& name, const std::string& output) {
  std::string s = "#!/bin/bash\n";
  s += fmt::format("#SBATCH --job-name={}\n", name);
  if (!o.partition.empty()) s += fmt::format("#SBATCH --partition={}\n", o.partition);
  s += fmt::format("#SBATCH --time={}\n", o.time);
  s += fmt::format("#SBATCH --output={}\n", output);
  return s;
}

}  // namespace

SlurmScripts slurm_scripts(const SlurmOptions& o) {
  if (o.array < 1) fail("--array {} must be at least 1 (the number of Slurm tasks, each a shard of the batch)", o.array);
  if (o.cpus_per_task < 1) fail("--jobs {} must be at least 1", o.cpus_per_task);
  if (!valid_time(o.time)) fail("--time '{}' is not a Slurm time limit (minutes, HH:MM:SS or D-HH:MM:SS)", o.time);
  if (!std::all_of(o.partition.begin(), o.partition.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-' || c == '.'; }))
    fail("--partition '{}' holds characters a partition name does not", o.partition);
  const std::string logs = o.out + "/slurm";
  SlurmScripts s;
  std::string& a = s.array_script;
  a = header(o, o.job_name, logs + "/%x-%A_%a.out");
  a += fmt::format("#SBATCH --array=0-{}\n", o.array - 1);
  a += fmt::format("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
  a += "#SBATCH --ntasks=1\n";
  a += "# Written by hdm batch --slurm: task i of the array runs shard i of the batch (docs/batch.md).\n";
  a += "set -euo pipefail\n";
  std::string cmd = fmt::format("{} batch {} -o {} --shard \"$SLURM_ARRAY_TASK_ID/{}\" --jobs \"${{SLURM_CPUS_PER_TASK:-{}}}\"", shell_quote(o.hdm),
                                shell_quote(o.input), shell_quote(o.out), o.array, o.cpus_per_task);
  cmd += " --catalog ";
  if (!o.catalog.empty())
    cmd += shell_quote(o.catalog);
  else
    cmd.append(shell_quote(o.out)).append("/catalog-shard-\"$SLURM_ARRAY_TASK_ID\".sqlite");
  for (const std::string& arg : o.batch_args) cmd.append(" ").append(shell_quote(arg));
  // A trial's failure is in the catalog; the task fails only when the batch itself could not run.
  a.append("exec ").append(cmd).append("\n");
  if (o.catalog.empty()) {
    std::string& m = s.merge_script;
    m = header(o, o.job_name + "-merge", logs + "/%x-%j.out");
    m += "#SBATCH --ntasks=1\n";
    m += "# Written by hdm batch --slurm: runs after the array and merges its per-shard catalogs.\n";
    m += "set -euo pipefail\n";
    m += "shards=()\n";
    m += fmt::format("for i in $(seq 0 {}); do\n", o.array - 1);
    m += fmt::format("  f={}/catalog-shard-$i.sqlite\n", shell_quote(o.out));
    m += "  if [ -f \"$f\" ]; then shards+=(\"$f\"); else echo \"hdm-merge: shard $i wrote no catalog ($f)\" >&2; fi\n";
    m += "done\n";
    // Merged into a new file, then renamed over the catalog: a rerun never merges a shard twice.
    m += fmt::format("rm -f {0}/catalog.sqlite.merging\n{1} catalog merge \"${{shards[@]}}\" -o {0}/catalog.sqlite.merging\n", shell_quote(o.out),
                     shell_quote(o.hdm));
    m += fmt::format("mv -f {0}/catalog.sqlite.merging {0}/catalog.sqlite\n", shell_quote(o.out));
  }
  return s;
}

}  // namespace hdm
