#include "cli/tar_gz.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <vector>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"

namespace hdm::cli {

namespace {

namespace fs = std::filesystem;

// An octal number in a ustar field of `width` bytes (digits, then NUL).
void octal(char* field, std::size_t width, unsigned long long value) {
  const std::string digits = fmt::format("{:0{}o}", value, width - 1);
  std::memcpy(field, digits.data(), std::min(digits.size(), width - 1));
}

std::string header(const std::string& path, unsigned long long size, long long mtime) {
  std::string h(512, '\0');
  std::string name = path, prefix;
  if (name.size() > 100) {  // split at a '/' into prefix (155) and name (100)
    const auto cut = name.rfind('/', 155);
    if (cut == std::string::npos || name.size() - cut - 1 > 100) fail("the path {} is too long for a tar archive", path);
    prefix = name.substr(0, cut);
    name = name.substr(cut + 1);
  }
  std::memcpy(&h[0], name.data(), name.size());
  octal(&h[100], 8, 0644);
  octal(&h[108], 8, 0);
  octal(&h[116], 8, 0);
  octal(&h[124], 12, size);
  octal(&h[136], 12, static_cast<unsigned long long>(std::max(0LL, mtime)));
  std::memset(&h[148], ' ', 8);  // the checksum counts its own field as spaces
  h[156] = '0';                  // a regular file
  std::memcpy(&h[257], "ustar", 6);
  std::memcpy(&h[263], "00", 2);
  std::memcpy(&h[345], prefix.data(), prefix.size());
  unsigned sum = 0;
  for (unsigned char c : h) sum += c;
  const std::string chk = fmt::format("{:06o}", sum);
  std::memcpy(&h[148], chk.data(), 6);
  h[154] = '\0';
  h[155] = ' ';
  return h;
}

}  // namespace

std::string gzipped(const std::string& text) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) return {};
  std::string out(deflateBound(&z, static_cast<uLong>(text.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  z.avail_in = static_cast<uInt>(text.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return rc == Z_STREAM_END ? out : std::string();
}

std::string tar_gz_folder(const std::string& dir, const std::string& top) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !e.is_symlink()) files.push_back(fs::relative(e.path(), dir));
  std::sort(files.begin(), files.end());
  std::string tar;
  for (const fs::path& rel : files) {
    const std::string content = read_text_file((fs::path(dir) / rel).string());
    const auto written = fs::last_write_time(fs::path(dir) / rel);
    const auto mtime = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::file_clock::to_sys(written).time_since_epoch()).count();
    tar += header(top + "/" + rel.generic_string(), content.size(), mtime);
    tar += content;
    tar.append((512 - content.size() % 512) % 512, '\0');
  }
  tar.append(1024, '\0');  // two empty blocks end the archive
  const std::string gz = gzipped(tar);
  if (gz.empty()) fail("could not compress the archive of {}", dir);
  return gz;
}

}  // namespace hdm::cli
