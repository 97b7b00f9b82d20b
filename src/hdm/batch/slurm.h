#pragma once
// `hdm batch --slurm`: the sbatch job-array script in which task i of K runs `hdm batch --shard i/K`
// (docs/batch.md). Against a PostgreSQL catalog every task writes the one shared catalog; with SQLite
// each task writes OUT/catalog-shard-i.sqlite and a merge job, run after the array, merges them into
// OUT/catalog.sqlite (hdm catalog merge).
#include <string>
#include <vector>

namespace hdm {

struct SlurmOptions {
  std::string hdm;        // the hdm executable, absolute
  std::string input;      // the manifest or folder, absolute
  std::string out;        // the output folder, absolute
  std::string catalog;    // a postgresql:// URL, or "" for per-shard SQLite files and a merge job
  std::string partition;  // "" = the cluster's default
  int array = 4;          // K tasks
  std::string time = "02:00:00";  // per task, Slurm's [D-]HH:MM:SS
  int cpus_per_task = 2;          // each task's --jobs
  std::string job_name = "hdm-batch";
  std::vector<std::string> batch_args;  // more `hdm batch` options for every task (--params FILE, --set K=V, ...)
};

struct SlurmScripts {
  std::string array_script;  // OUT/slurm/hdm-batch.sbatch
  std::string merge_script;  // OUT/slurm/hdm-merge.sbatch ("" with PostgreSQL)
};

// Throws hdm::Error for an array size below 1, a time Slurm would not take, or a partition name with
// characters a shell would read.
SlurmScripts slurm_scripts(const SlurmOptions& options);

// A word quoted for a POSIX shell ('…' with ' written as '\'').
std::string shell_quote(const std::string& word);

}  // namespace hdm
