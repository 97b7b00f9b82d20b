// read_input_file: regular files only, bounded size, the path and its kind named in the error.
#include "hdm/core/input_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "support/test_support.h"

namespace hdm {
namespace {

std::string error_reading(const std::string& path) {
  try {
    (void)read_input_file(path);
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

TEST(InputFile, ReadsARegularFileWhole) {
  const std::string path = test::temp_dir("input") + "/a.trc";
  const std::string content("abc\0def\r\n", 9);
  write_text_file(path, content);
  EXPECT_EQ(read_input_file(path), content);
  EXPECT_EQ(read_text_file(path), content);
}

TEST(InputFile, RefusesWhatIsNotARegularFile) {
  const std::string dir = test::temp_dir("input");
  const std::string fifo = dir + "/f.c3d";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  EXPECT_EQ(error_reading(fifo).rfind(fifo + ": is a FIFO, not a regular file", 0), 0u) << error_reading(fifo);
  EXPECT_EQ(error_reading(dir).rfind(dir + ": is a directory, not a regular file", 0), 0u) << error_reading(dir);
  EXPECT_EQ(error_reading("/dev/null").rfind("/dev/null: is a character device, not a regular file", 0), 0u);
  std::filesystem::create_symlink("/dev/zero", dir + "/z.c3d");
  EXPECT_NE(error_reading(dir + "/z.c3d").find("is a character device"), std::string::npos);
  EXPECT_NE(error_reading(dir + "/absent.c3d").find("cannot open file for reading"), std::string::npos);
}

TEST(InputFile, SizeBoundIsTwoGibibytes) {
  EXPECT_EQ(kMaxInputFileBytes, std::uint64_t{2147483648});
  // A sparse file just over the bound is refused before anything is read.
  const std::string path = test::temp_dir("input") + "/huge.c3d";
  write_text_file(path, "");
  std::error_code ec;
  std::filesystem::resize_file(path, kMaxInputFileBytes + 1, ec);
  if (ec) GTEST_SKIP() << "cannot make a sparse file here: " << ec.message();
  EXPECT_NE(error_reading(path).find("more than the 2147483648 bytes (2 GiB)"), std::string::npos) << error_reading(path);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace hdm
