#include "support/test_support.h"

#include <cmath>
#include <sys/wait.h>

#include <array>
#include <fstream>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include <fmt/format.h>

namespace hdm::test {

std::string shared_data_dir() {
  if (const char* e = std::getenv("HDM_SHARED_DATA")) return e;
  return HDM_DEFAULT_SHARED_DATA;
}

std::optional<std::string> shared_file(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(shared_data_dir()) / relative;
  if (!std::filesystem::exists(p)) return std::nullopt;
  return p.string();
}

std::string source_dir() {
  return HDM_SOURCE_DIR;
}

std::string hdm_executable() {
  return HDM_EXECUTABLE;
}

std::string temp_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string leaf = name;
  if (info) leaf = std::string(info->test_suite_name()) + "_" + info->name() + "_" + name;
  // One root per checkout, so that two suites running at once (a CI clone beside a working tree) never
  // share a test's folder.
  const std::string root = fmt::format("hdm-tests-{:08x}", std::hash<std::string>{}(HDM_SOURCE_DIR) & 0xffffffffu);
  const std::filesystem::path p = std::filesystem::temp_directory_path() / root / leaf;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

CliRun run_hdm(const std::string& args, bool with_stderr) {
  const std::string cmd = hdm_executable() + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

Agreement agree(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0, se = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    se += (x[i] - y[i]) * (x[i] - y[i]);
  }
  return {mx - my, sxy / std::sqrt(sxx * syy), std::sqrt(se / n)};
}

}  // namespace hdm::test
