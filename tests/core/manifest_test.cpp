// manifest.json: every file with its size and SHA-256, and the check that finds what changed.
#include "hdm/core/manifest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/sha256.h"
#include "support/test_support.h"

namespace hdm {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A small output folder: two files at the top, one in a subfolder, and its manifest.
std::string folder_with_manifest(const std::string& name) {
  const std::string dir = test::temp_dir(name);
  test::write_file(dir + "/summary.json", "{}\n");
  test::write_file(dir + "/power.sto", "power\n1 2 3\n");
  fs::create_directory(dir + "/id");
  test::write_file(dir + "/id/grf.mot", "grf\n");
  Manifest m;
  m.hdm_version = "9.9.9";
  m.command_line = "hdm analyze walk.c3d -o out";
  m.started_utc = "2024-05-01T12:00:00Z";
  m.finished_utc = "2024-05-01T12:00:04Z";
  write_manifest(dir, m);
  return dir;
}

TEST(Manifest, ListsEveryFileWithItsSizeAndHashSorted) {
  const std::string dir = folder_with_manifest("list");
  const Manifest m = read_manifest(dir);
  ASSERT_EQ(m.files.size(), 3u);
  EXPECT_EQ(m.files[0].path, "id/grf.mot");
  EXPECT_EQ(m.files[1].path, "power.sto");
  EXPECT_EQ(m.files[2].path, "summary.json");
  EXPECT_EQ(m.files[1].bytes, 12u);
  EXPECT_EQ(m.files[1].sha256, sha256_hex("power\n1 2 3\n"));
  EXPECT_EQ(m.command_line, "hdm analyze walk.c3d -o out");
  EXPECT_EQ(m.hdm_version, "9.9.9");
  const nlohmann::json j = nlohmann::json::parse(read_text_file(dir + "/manifest.json"));
  EXPECT_EQ(j["format"], kManifestFormat);
  EXPECT_EQ(j["started_utc"], "2024-05-01T12:00:00Z");
  EXPECT_TRUE(is_hdm_output(dir));
}

TEST(Manifest, AWholeFolderVerifies) {
  const ManifestCheck c = verify_manifest(folder_with_manifest("whole"));
  EXPECT_TRUE(c.ok()) << c.problems.front();
  EXPECT_EQ(c.manifest.files.size(), 3u);
}

// Same size, different bytes: only the hash tells.
TEST(Manifest, AModifiedFileIsFound) {
  const std::string dir = folder_with_manifest("modified");
  test::write_file(dir + "/power.sto", "power\n1 2 4\n");
  const ManifestCheck c = verify_manifest(dir);
  EXPECT_FALSE(c.ok());
  EXPECT_THAT(c.problems, ElementsAre(HasSubstr("power.sto: SHA-256 differs")));
}

TEST(Manifest, AResizedMissingOrAddedFileIsFound) {
  const std::string dir = folder_with_manifest("changed");
  test::write_file(dir + "/summary.json", "{\"a\": 1}\n");
  fs::remove(dir + "/id/grf.mot");
  test::write_file(dir + "/id/replay.sto", "stale\n");
  const ManifestCheck c = verify_manifest(dir);
  EXPECT_THAT(c.problems, ::testing::UnorderedElementsAre(HasSubstr("summary.json: 9 bytes, the manifest lists 3"),
                                                          HasSubstr("id/grf.mot: listed in the manifest but missing"),
                                                          HasSubstr("id/replay.sto: not listed")));
}

TEST(Manifest, AFolderWithoutAnHdmManifestIsNotAnOutput) {
  const std::string dir = test::temp_dir("none");
  EXPECT_FALSE(is_hdm_output(dir));
  EXPECT_THROW(verify_manifest(dir), Error);
  test::write_file(dir + "/manifest.json", R"({"name": "a web app", "files": []})");
  EXPECT_FALSE(is_hdm_output(dir));
  try {
    (void)read_manifest(dir);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("not an hdm output manifest"));
  }
}

TEST(Manifest, ASymlinkInTheFolderIsRefused) {
  const std::string dir = test::temp_dir("symlink");
  test::write_file(dir + "/a.txt", "a");
  fs::create_symlink(dir + "/a.txt", dir + "/b.txt");
  try {
    (void)list_output_files(dir);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("b.txt is not a regular file"));
  }
}

TEST(Manifest, TimesAreIso8601Utc) {
  EXPECT_TRUE(std::regex_match(utc_now_iso8601(), std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z)"))) << utc_now_iso8601();
}

}  // namespace
}  // namespace hdm
