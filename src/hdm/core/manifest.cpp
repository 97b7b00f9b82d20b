#include "hdm/core/manifest.h"

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/sha256.h"

namespace hdm {

namespace fs = std::filesystem;

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::vector<ManifestFile> list_output_files(const std::string& folder) {
  std::vector<ManifestFile> files;
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, fs::directory_options::none, ec);
  if (ec) fail("{}: cannot list the output folder: {}", folder, ec.message());
  for (const fs::recursive_directory_iterator end; it != end; it.increment(ec)) {
    if (ec) fail("{}: cannot list the output folder: {}", folder, ec.message());
    const fs::path rel = it->path().lexically_relative(folder);
    const fs::file_status s = it->symlink_status(ec);
    if (ec) fail("{}: cannot read {}: {}", folder, rel.generic_string(), ec.message());
    if (fs::is_directory(s)) continue;
    if (!fs::is_regular_file(s))
      fail("{}: {} is not a regular file (a symlink or a special file); an output folder holds only the files hdm wrote", folder,
           rel.generic_string());
    if (rel == kManifestName) continue;
    files.push_back({rel.generic_string(), static_cast<std::uint64_t>(fs::file_size(it->path())), sha256_file(it->path().string())});
  }
  std::sort(files.begin(), files.end(), [](const ManifestFile& a, const ManifestFile& b) { return a.path < b.path; });
  return files;
}

nlohmann::json manifest_json(const Manifest& m) {
  nlohmann::json files = nlohmann::json::array();
  for (const ManifestFile& f : m.files) files.push_back({{"path", f.path}, {"bytes", f.bytes}, {"sha256", f.sha256}});
  return {{"format", kManifestFormat},      {"format_version", 1},           {"hdm_version", m.hdm_version},
          {"command_line", m.command_line}, {"started_utc", m.started_utc}, {"finished_utc", m.finished_utc},
          {"files", files}};
}

Manifest manifest_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || j.value("format", "") != kManifestFormat)
    fail("{}: not an hdm output manifest (no \"format\": \"{}\")", where, kManifestFormat);
  Manifest m;
  try {
    m.hdm_version = j.at("hdm_version").get<std::string>();
    m.command_line = j.at("command_line").get<std::string>();
    m.started_utc = j.at("started_utc").get<std::string>();
    m.finished_utc = j.at("finished_utc").get<std::string>();
    for (const nlohmann::json& f : j.at("files"))
      m.files.push_back({f.at("path").get<std::string>(), f.at("bytes").get<std::uint64_t>(), f.at("sha256").get<std::string>()});
  } catch (const nlohmann::json::exception& e) {
    fail("{}: damaged hdm manifest: {}", where, e.what());
  }
  return m;
}

Manifest write_manifest(const std::string& folder, Manifest manifest) {
  manifest.files = list_output_files(folder);
  write_text_file((fs::path(folder) / kManifestName).string(), manifest_json(manifest).dump(2) + "\n");
  return manifest;
}

Manifest read_manifest(const std::string& folder) {
  const std::string path = (fs::path(folder) / kManifestName).string();
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(path, ec)))
    fail("{}: no {} (not an hdm output folder, or written before hdm kept manifests)", folder, kManifestName);
  const nlohmann::json j = nlohmann::json::parse(read_text_file(path), nullptr, false);
  if (j.is_discarded()) fail("{}: not JSON; the manifest is damaged", path);
  return manifest_from_json(j, path);
}

bool is_hdm_output(const std::string& folder) {
  try {
    (void)read_manifest(folder);
    return true;
  } catch (const Error&) {
    return false;
  }
}

ManifestCheck verify_manifest(const std::string& folder) {
  ManifestCheck check;
  check.manifest = read_manifest(folder);
  std::map<std::string, const ManifestFile*> listed;
  for (const ManifestFile& f : check.manifest.files) listed[f.path] = &f;
  std::map<std::string, bool> seen;
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, fs::directory_options::none, ec);
  for (const fs::recursive_directory_iterator end; !ec && it != end; it.increment(ec)) {
    const std::string rel = it->path().lexically_relative(folder).generic_string();
    const fs::file_status s = it->symlink_status(ec);
    if (ec || fs::is_directory(s) || rel == kManifestName) continue;
    const auto l = listed.find(rel);
    if (!fs::is_regular_file(s)) {
      check.problems.push_back(fmt::format("{}: not a regular file (a symlink or a special file)", rel));
      seen[rel] = true;
      continue;
    }
    if (l == listed.end()) {
      check.problems.push_back(fmt::format("{}: not listed in the manifest (a file the run did not write)", rel));
      continue;
    }
    seen[rel] = true;
    const std::uint64_t bytes = fs::file_size(it->path(), ec);
    if (ec) {
      check.problems.push_back(fmt::format("{}: cannot read: {}", rel, ec.message()));
      ec.clear();
      continue;
    }
    if (bytes != l->second->bytes) {
      check.problems.push_back(fmt::format("{}: {} bytes, the manifest lists {} (changed after the run)", rel, bytes, l->second->bytes));
      continue;
    }
    if (sha256_file(it->path().string()) != l->second->sha256)
      check.problems.push_back(fmt::format("{}: SHA-256 differs from the manifest's (changed after the run)", rel));
  }
  if (ec) check.problems.push_back(fmt::format("cannot list the folder: {}", ec.message()));
  for (const ManifestFile& f : check.manifest.files)
    if (!seen.count(f.path)) check.problems.push_back(fmt::format("{}: listed in the manifest but missing", f.path));
  return check;
}

}  // namespace hdm
