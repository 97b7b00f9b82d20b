#pragma once
// Outputs that cannot lose or mix data (docs/outputs.md).
//
// A folder output (`hdm analyze|ik|id|experiment -o DIR`) is an OutputFolder, made before any
// computing: it checks that DIR overwrites no input and can be written, then makes a fresh staging
// folder beside it, "<DIR>.hdm-tmp-<pid>-<random>" in the same parent, where the run writes. commit()
// writes manifest.json (manifest.h) last, then swaps the staging folder in with one atomic
// renameat2(RENAME_EXCHANGE) (a plain rename when DIR does not exist yet) and removes the previous
// result. So DIR holds the previous run whole or the new run whole, never a mix and never a stale
// file of an earlier run, whenever the process stops. A staging folder left by a killed run is removed
// by the next run into the same DIR (once its pid is gone); remove_staging_on_signal() removes this
// process's from a SIGINT/SIGTERM handler.
//
// A file output (`hdm synth -o x.c3d`, `hdm calibrate -o subject.toml`, `hdm convert IN OUT`) is
// checked the same way before computing (check_output_files) and written by write_text_file
// (file_util.h): a temporary file in its folder, synced, renamed over it.
#include <string>
#include <vector>

namespace hdm {

// Throws hdm::Error when `output` (a file the run will write) is one of `inputs` (the files it reads)
// by resolved path (so "./x.c3d" and a symlink count) or by device and inode (a hard link). The message
// names both and says to give another output path. Empty inputs and inputs that name no file (a
// built-in marker set's name) are skipped.
void check_not_an_input(const std::string& output, const std::vector<std::string>& inputs);

// Before computing: for each file in `outputs`, that it is no input (check_not_an_input), is a regular
// file or absent (not a folder, a device or a FIFO), and that its folder exists (it is made when
// absent) and a file can be created in it. Also removes write_text_file temporaries of these names that
// a killed run left (pid gone). Throws hdm::Error naming the path and the cause.
void check_output_files(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

class OutputFolder {
 public:
  // Checks, before computing, and throws hdm::Error naming the path and what to do when:
  //   - `target` is an input or holds one (the swap would remove it), compared by resolved path;
  //   - `target` exists and is not a folder;
  //   - `target` is a non-empty folder that is not an hdm output (no manifest.json: the user's own
  //     data), or an hdm output holding files its manifest does not list (added after the run);
  //   - the parent folder cannot be made or written (making the staging folder is the test).
  // `command_line` goes into the manifest. The run then writes into staging().
  OutputFolder(std::string target, const std::vector<std::string>& inputs, std::string command_line = {});
  // Removes the staging folder unless commit() swapped it in; an abandoned run leaves DIR as it was.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // The folder as given (for messages and for paths written into the results).
  [[nodiscard]] const std::string& target() const { return target_; }
  // Where the run writes: an absolute path beside target().
  [[nodiscard]] const std::string& staging() const { return staging_; }
  // staging()/relative.
  [[nodiscard]] std::string path(const std::string& relative) const;
  [[nodiscard]] bool committed() const { return committed_; }

  // Writes manifest.json (every file in staging(), the command line, hdm's version, start and end
  // time), syncs the files and folders, checks the target again (it may have changed while the run
  // computed) and swaps the staging folder in; then removes the previous result. Throws hdm::Error when
  // the swap fails, leaving the target as it was. Call once.
  void commit();

 private:
  std::string target_;
  std::string target_abs_;  // resolved, absolute
  std::string parent_abs_;
  std::string staging_;
  std::string command_line_;
  std::string started_utc_;
  unsigned mode_ = 0755;
  int slot_ = -1;
  bool committed_ = false;
};

// The prefix of an OutputFolder's staging folders for a target named `name` ("<name>.hdm-tmp-").
std::string staging_folder_prefix(const std::string& name);

// Removes every staging folder and temporary file this process is writing. Async-signal-safe (no
// allocation, no lock: openat/getdents64/unlinkat only), for a SIGINT/SIGTERM handler that then
// re-raises the signal; the interrupted run leaves the previous result whole.
void remove_staging_on_signal() noexcept;

}  // namespace hdm
