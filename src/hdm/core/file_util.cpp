#include "hdm/core/file_util.h"

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hdm/core/error.h"
#include "hdm/core/staging_registry_internal.h"
#include "hdm/core/input_file.h"

namespace hdm {

namespace {

// Longest part of the file's own name kept in its temporary name, so the temporary name stays within
// NAME_MAX (255) with the prefix and suffix around it.
constexpr std::size_t kNameKept = 200;

// Writes every byte, retrying short writes and EINTR; false with errno set on failure.
bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

// Syncs a folder so a rename inside it survives a power cut. Best effort: some file systems refuse.
void sync_folder(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

std::string random_name_part(int n) {
  static constexpr char kAlphabet[] = "0123456789abcdefghijklmnopqrstuvwxyz";
  if (n <= 0) return {};
  std::string out(static_cast<std::size_t>(n), '0');
  unsigned char bytes[64];
  const std::size_t want = std::min<std::size_t>(sizeof bytes, static_cast<std::size_t>(n));
  ssize_t got = ::getrandom(bytes, want, 0);
  if (got != static_cast<ssize_t>(want)) {
    // No kernel randomness (very old kernel or seccomp): the clock and a counter, still never reused
    // within the process; O_EXCL keeps a guessed name from being followed.
    static std::atomic<unsigned long long> counter{0};
    unsigned long long x = static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
                           (++counter * 0x9e3779b97f4a7c15ULL);
    for (std::size_t i = 0; i < want; ++i) {
      x ^= x >> 33;
      x *= 0xff51afd7ed558ccdULL;
      bytes[i] = static_cast<unsigned char>(x >> 56);
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = kAlphabet[bytes[i % want] % 36];
  return out;
}

std::string temporary_file_prefix(const std::string& name) {
  std::string prefix(1, '.');
  prefix.append(name, 0, kNameKept);
  prefix += ".hdm-";
  return prefix;
}

void write_text_file(const std::string& path, std::string_view content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..")
    fail("{}: not a file name to write (give a file path such as out/summary.json)", path);
  const fs::path dir = target.parent_path();
  int fd = -1;
  std::string tmp;
  for (int attempt = 0; fd < 0; ++attempt) {
    tmp = (dir / (temporary_file_prefix(name) + std::to_string(::getpid()) + "-" + random_name_part(10))).string();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) break;
    if (errno != EEXIST || attempt >= 20)
      fail("{}: cannot open for writing: {} (check that the folder exists and is writable)", path, std::strerror(errno));
  }
  const int slot = detail::register_staging(tmp.c_str(), false);
  const auto give_up = [&](const std::string& what, const std::string& hint = "") {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    detail::unregister_staging(slot);
    fail("{}: {}: {}{}", path, what, std::strerror(err), err == ENOSPC ? " (the disk is full)" : hint);
  };
  if (!write_all(fd, content)) give_up("write failed");
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) give_up("cannot sync the written file to disk");
  if (::close(fd) != 0) {
    fd = -1;
    give_up("write failed");
  }
  fd = -1;
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const bool is_folder = errno == EISDIR || errno == ENOTEMPTY || errno == EEXIST;
    give_up("cannot move the finished file into place", is_folder ? " (a folder has that name; choose a file name)" : "");
  }
  detail::unregister_staging(slot);
  sync_folder(dir);
}

std::string read_text_file(const std::string& path) {
  return read_input_file(path);
}

std::string file_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace hdm
