#include "hdm/core/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hdm/core/error.h"

namespace hdm {

namespace {

const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

// Closes the descriptor on every way out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_input_file(const std::string& path) {
  // O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one. open()
  // follows symlinks, so fstat sees the target.
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) fail("{}: cannot open file for reading: {} (check the path)", path, std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) fail("{}: cannot query the file: {}", path, std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    fail("{}: is {}, not a regular file; hdm reads trial and model files only (give the path of a file)", path, file_kind(st.st_mode));
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > kMaxInputFileBytes)
    fail("{}: is {} bytes, more than the {} bytes (2 GiB) hdm reads; is it really a trial file?", path, size, kMaxInputFileBytes);
  // Back to blocking reads for the regular file.
  const int flags = ::fcntl(f.fd, F_GETFL);
  if (flags >= 0) (void)::fcntl(f.fd, F_SETFL, flags & ~O_NONBLOCK);
  std::string out(static_cast<std::size_t>(size), '\0');
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t n = ::read(f.fd, out.data() + got, out.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("{}: read failed after {} of {} bytes: {}", path, got, size, std::strerror(errno));
    }
    if (n == 0) break;  // the file shrank while being read: keep what is there
    got += static_cast<std::size_t>(n);
  }
  out.resize(got);
  return out;
}

}  // namespace hdm
