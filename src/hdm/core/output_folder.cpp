#include "hdm/core/output_folder.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/manifest.h"
#include "hdm/core/staging_registry_internal.h"
#include "hdm/core/version.h"

namespace hdm {

namespace fs = std::filesystem;

// --- the staging registry and its signal-safe removal ------------------------------------------------

namespace {

constexpr int kSlots = 16;
enum SlotState : int { kFree = 0, kFilling = 1, kFolder = 2, kFile = 3 };

struct Slot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX] = {};
};
Slot g_slots[kSlots];

// Removes `name` under the open folder `dir_fd` (a file, or a folder with everything in it) without
// allocating: only openat, getdents64, unlinkat and close, each async-signal-safe.
void remove_tree_at(int dir_fd, const char* name, int depth) noexcept {
  if (::unlinkat(dir_fd, name, 0) == 0 || errno == ENOENT) return;
  if (depth > 32) return;
  const int fd = ::openat(dir_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  // struct linux_dirent64: d_ino (8 bytes), d_off (8), d_reclen (2), d_type (1), then d_name.
  constexpr std::size_t kReclenOffset = 16, kNameOffset = 19;
  alignas(8) char buf[2048];
  for (int pass = 0; pass < 64; ++pass) {
    bool any = false;
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        unsigned short reclen = 0;
        std::memcpy(&reclen, buf + off + kReclenOffset, sizeof reclen);
        if (reclen == 0) break;
        const char* entry = buf + off + kNameOffset;
        off += reclen;
        if (std::strcmp(entry, ".") == 0 || std::strcmp(entry, "..") == 0) continue;
        any = true;
        remove_tree_at(fd, entry, depth + 1);
      }
    }
    if (!any) break;
  }
  ::close(fd);
  ::unlinkat(dir_fd, name, AT_REMOVEDIR);
}

}  // namespace

namespace detail {

int register_staging(const char* path, bool is_folder) noexcept {
  if (std::strlen(path) >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_slots[i].state.compare_exchange_strong(expected, kFilling, std::memory_order_acq_rel)) continue;
    std::strcpy(g_slots[i].path, path);
    g_slots[i].state.store(is_folder ? kFolder : kFile, std::memory_order_release);
    return i;
  }
  return -1;
}

void unregister_staging(int slot) noexcept {
  if (slot >= 0 && slot < kSlots) g_slots[slot].state.store(kFree, std::memory_order_release);
}

}  // namespace detail

void remove_staging_on_signal() noexcept {
  const int saved = errno;
  for (Slot& s : g_slots) {
    const int state = s.state.load(std::memory_order_acquire);
    if (state == kFolder) remove_tree_at(AT_FDCWD, s.path, 0);
    if (state == kFile) ::unlinkat(AT_FDCWD, s.path, 0);
  }
  errno = saved;
}

// --- checks -------------------------------------------------------------------------------------------

namespace {

// The path made absolute with every symlink and "." / ".." resolved, as far as it exists.
fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) abs = p;
  fs::path r = fs::weakly_canonical(abs, ec);
  if (ec) return abs.lexically_normal();
  // weakly_canonical keeps a trailing separator ("out/" -> ".../out/"), whose filename is empty.
  if (!r.has_filename() && r.has_relative_path()) r = r.parent_path();
  return r;
}

// True when `p` is `folder` or lies inside it (both resolved).
bool inside(const fs::path& p, const fs::path& folder) {
  auto a = folder.begin();
  auto b = p.begin();
  for (; a != folder.end(); ++a, ++b)
    if (b == p.end() || *a != *b) return false;
  return true;
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

bool names_a_file(const std::string& p) {
  struct stat st {};
  return !p.empty() && ::stat(p.c_str(), &st) == 0;
}

// Removes entries of `parent` named prefix + "<pid>-..." whose process is gone: a staging folder or a
// temporary file a killed run left.
void remove_stale(const fs::path& parent, const std::string& prefix) {
  std::error_code ec;
  fs::directory_iterator it(parent, ec);
  if (ec) return;
  const pid_t self = ::getpid();
  for (const fs::directory_iterator end; it != end; it.increment(ec)) {
    if (ec) return;
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    char* stop = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &stop, 10);
    if (pid <= 0 || *stop != '-' || pid == self) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to ask)
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

// The folder's entries (relative, '/' between folders) that the manifest does not list; at most `most`.
std::vector<std::string> unlisted_entries(const fs::path& folder, std::size_t most) {
  std::vector<std::string> out;
  std::set<std::string> listed;
  for (const ManifestFile& f : read_manifest(folder.string()).files) listed.insert(f.path);
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, ec);
  for (const fs::recursive_directory_iterator end; !ec && it != end && out.size() < most; it.increment(ec)) {
    const std::string rel = it->path().lexically_relative(folder).generic_string();
    std::error_code sc;
    if (fs::is_directory(it->symlink_status(sc)) || rel == kManifestName) continue;
    if (!listed.count(rel)) out.push_back(rel);
  }
  return out;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Makes `folder` (and its parents) when absent; throws naming the folder when it cannot.
void make_folder(const fs::path& folder, const std::string& for_output) {
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return;
  if (fs::exists(folder, ec)) fail("{}: cannot write there: {} is not a folder", for_output, folder.string());
  fs::create_directories(folder, ec);
  if (ec) fail("{}: cannot create the folder {}: {} (check the path and that its parent is writable)", for_output, folder.string(), ec.message());
}

void sync_path(const std::string& path, bool folder) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (folder ? O_DIRECTORY : 0));
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

// Syncs every file and folder under `root`, then `root` itself.
void sync_tree(const std::string& root) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code sc;
    sync_path(it->path().string(), fs::is_directory(it->symlink_status(sc)));
  }
  sync_path(root, true);
}

unsigned process_umask() {
  const mode_t m = ::umask(0);
  ::umask(m);
  return static_cast<unsigned>(m);
}

// Throws unless the existing `target` may be replaced whole: an empty folder, or an hdm output holding
// only what its manifest lists.
void check_replaceable(const fs::path& target, const std::string& given) {
  std::error_code ec;
  const fs::file_status s = fs::status(target, ec);
  if (!fs::is_directory(s))
    fail("{}: exists and is not a folder; give a folder path for the output (-o), or remove the file", given);
  if (fs::is_empty(target, ec)) return;
  if (!is_hdm_output(target.string()))
    fail("{}: the folder is not empty and is not an hdm output (it has no {}); hdm replaces its output folder whole, so choose a new "
         "or empty folder for -o",
         given, kManifestName);
  const std::vector<std::string> extra = unlisted_entries(target, 4);
  if (!extra.empty())
    fail("{}: holds files the last hdm run there did not write ({}{}); hdm replaces its output folder whole, so move them out or "
         "choose another folder for -o",
         given, joined(extra), extra.size() >= 4 ? ", ..." : "");
}

}  // namespace

std::string staging_folder_prefix(const std::string& name) {
  return name + ".hdm-tmp-";
}

void check_not_an_input(const std::string& output, const std::vector<std::string>& inputs) {
  const fs::path out = resolved(output);
  for (const std::string& in : inputs) {
    if (!names_a_file(in)) continue;
    if (resolved(in) == out || same_file(in, output))
      fail("{}: is the input {}; writing it would replace the input. Give another output path", output, in);
  }
}

void check_output_files(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  for (const std::string& output : outputs) {
    if (output.empty()) fail("an output path is empty; give a file path");
    check_not_an_input(output, inputs);
    const fs::path out(output);
    const std::string name = out.filename().string();
    if (name.empty() || name == "." || name == "..") fail("{}: not a file name; give a file path for the output", output);
    struct stat st {};
    if (::stat(output.c_str(), &st) == 0) {
      if (S_ISDIR(st.st_mode)) fail("{}: is a folder; give a file path for the output", output);
      if (!S_ISREG(st.st_mode)) fail("{}: exists and is not a regular file (a device, FIFO or socket); give another output path", output);
    }
    const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
    make_folder(dir, output);
    remove_stale(dir, temporary_file_prefix(name));
    // Creating a file is the one test of writability that holds for every user and file system.
    const std::string probe = (dir / (temporary_file_prefix(name) + std::to_string(::getpid()) + "-" + random_name_part(10))).string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0) fail("{}: cannot write in the folder {}: {} (check that it is writable)", output, dir.string(), std::strerror(errno));
    ::close(fd);
    ::unlink(probe.c_str());
  }
}

// --- OutputFolder -----------------------------------------------------------------------------------

OutputFolder::OutputFolder(std::string target, const std::vector<std::string>& inputs, std::string command_line)
    : target_(std::move(target)), command_line_(std::move(command_line)), started_utc_(utc_now_iso8601()) {
  if (target_.empty()) fail("the output folder's path is empty; give one with -o");
  const fs::path abs = resolved(target_);
  if (!abs.has_parent_path() || abs == abs.root_path() || abs.filename() == "..")
    fail("{}: cannot be an output folder (it resolves to {}); give a folder path below it", target_, abs.string());
  target_abs_ = abs.string();
  parent_abs_ = abs.parent_path().string();
  for (const std::string& in : inputs) {
    if (!names_a_file(in)) continue;
    if (resolved(in) == abs || same_file(in, target_))
      fail("{}: is the input {}; writing the output folder there would replace the input. Choose another output folder (-o)", target_, in);
    if (inside(resolved(in), abs))
      fail("{}: the output folder holds the input {}; hdm replaces its output folder whole, which would remove the input. Choose "
           "another output folder (-o)",
           target_, in);
  }
  struct stat st {};
  const bool exists = ::stat(target_abs_.c_str(), &st) == 0;
  if (exists) check_replaceable(abs, target_);
  mode_ = exists ? (static_cast<unsigned>(st.st_mode) & 07777u) : (0777u & ~process_umask());
  make_folder(abs.parent_path(), target_);
  const std::string prefix = staging_folder_prefix(abs.filename().string());
  remove_stale(abs.parent_path(), prefix);
  std::string templ = (abs.parent_path() / (prefix + std::to_string(::getpid()) + "-XXXXXX")).string();
  // The signals the CLI's handler catches wait while the folder is made and registered, so the handler
  // never misses a staging folder that exists.
  sigset_t block, previous;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
  pthread_sigmask(SIG_BLOCK, &block, &previous);
  const bool made = ::mkdtemp(templ.data()) != nullptr;
  const int err = errno;
  if (made) slot_ = detail::register_staging(templ.c_str(), true);
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (!made)
    fail("{}: cannot write in the folder {}: {} (check that it is writable, or choose another output folder)", target_, parent_abs_,
         std::strerror(err));
  staging_ = templ;
  ::chmod(staging_.c_str(), static_cast<mode_t>(mode_));
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  detail::unregister_staging(slot_);
}

std::string OutputFolder::path(const std::string& relative) const {
  return staging_ + "/" + relative;
}

void OutputFolder::commit() {
  if (committed_) fail("{}: the output folder was committed already", target_);
  Manifest m;
  m.hdm_version = kVersion;
  m.command_line = command_line_;
  m.started_utc = started_utc_;
  m.finished_utc = utc_now_iso8601();
  write_manifest(staging_, m);
  sync_tree(staging_);
  struct stat st {};
  if (::lstat(target_abs_.c_str(), &st) == 0) {
    check_replaceable(target_abs_, target_);  // it may have changed while the run computed
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_abs_.c_str(), RENAME_EXCHANGE) != 0) {
      if (errno != EINVAL && errno != ENOSYS)
        fail("{}: cannot swap the new results in: {} (the previous results are untouched)", target_, std::strerror(errno));
      // A file system without RENAME_EXCHANGE: move the old folder aside, then the new one in. A kill
      // between the two leaves no target folder; the old one stays beside it as a staging folder.
      const std::string aside = staging_ + "-old";
      if (::rename(target_abs_.c_str(), aside.c_str()) != 0)
        fail("{}: cannot move the previous results aside: {} (they are untouched)", target_, std::strerror(errno));
      if (::rename(staging_.c_str(), target_abs_.c_str()) != 0) {
        const int err = errno;
        (void)::rename(aside.c_str(), target_abs_.c_str());
        fail("{}: cannot move the new results in: {} (the previous results are back in place)", target_, std::strerror(err));
      }
      if (::rename(aside.c_str(), staging_.c_str()) != 0) {
        std::error_code ec;
        fs::remove_all(aside, ec);
      }
    }
  } else {
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_abs_.c_str(), RENAME_NOREPLACE) != 0) {
      if (errno == EEXIST) fail("{}: appeared while hdm ran; run again to replace it", target_);
      if ((errno != EINVAL && errno != ENOSYS) || ::rename(staging_.c_str(), target_abs_.c_str()) != 0)
        fail("{}: cannot move the new results into place: {}", target_, std::strerror(errno));
    }
  }
  committed_ = true;
  sync_path(parent_abs_, true);
  std::error_code ec;
  fs::remove_all(staging_, ec);  // the previous results, after the exchange; nothing after a rename
  detail::unregister_staging(slot_);
  slot_ = -1;
}

}  // namespace hdm
