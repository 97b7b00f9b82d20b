#pragma once
// manifest.json: what an output folder holds, written last by OutputFolder::commit()
// (output_folder.h) and checked by verify_manifest (`hdm verify FOLDER`):
//
//   {"format": "hdm-output-manifest", "format_version": 1,
//    "hdm_version": "0.1.0", "command_line": "hdm analyze walk.c3d -o out",
//    "started_utc": "2024-05-01T12:00:00Z", "finished_utc": "2024-05-01T12:00:04Z",
//    "files": [{"path": "id/grf.mot", "bytes": 1234, "sha256": "<64 hex digits>"}, ...]}
//
// `files` lists every regular file in the folder and its subfolders but manifest.json itself, sorted
// by path ('/' between folders, relative to the output folder), so `sha256sum` checks any one of them.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace hdm {

inline constexpr const char* kManifestName = "manifest.json";
inline constexpr const char* kManifestFormat = "hdm-output-manifest";

struct ManifestFile {
  std::string path;  // relative to the output folder, '/' between folders
  std::uint64_t bytes = 0;
  std::string sha256;  // 64 lower-case hexadecimal digits
};

struct Manifest {
  std::string hdm_version;
  std::string command_line;  // the run's argv joined by spaces; "" when not run from the command line
  std::string started_utc;   // ISO 8601, e.g. 2024-05-01T12:00:00Z
  std::string finished_utc;
  std::vector<ManifestFile> files;
};

// The current time as ISO 8601 UTC to the second ("2024-05-01T12:00:00Z").
std::string utc_now_iso8601();

// Every regular file under `folder` but a top-level manifest.json, with its size and SHA-256, sorted
// by path. Throws hdm::Error naming the entry when the folder holds a symlink or anything that is not
// a regular file or a folder (an output folder holds only what hdm wrote).
std::vector<ManifestFile> list_output_files(const std::string& folder);

nlohmann::json manifest_json(const Manifest& manifest);
// Throws hdm::Error naming `where` when the JSON is not an hdm manifest.
Manifest manifest_from_json(const nlohmann::json& j, const std::string& where);

// Lists the folder's files (list_output_files) into `manifest.files` and writes folder/manifest.json
// atomically. Returns the manifest written.
Manifest write_manifest(const std::string& folder, Manifest manifest);

// Reads folder/manifest.json. Throws hdm::Error naming the file when it is absent, is not JSON or is
// not an hdm manifest.
Manifest read_manifest(const std::string& folder);

// True when folder/manifest.json is a regular file that parses as an hdm manifest.
bool is_hdm_output(const std::string& folder);

struct ManifestCheck {
  Manifest manifest;
  // One line per difference, naming the file: missing, a different size or SHA-256 (changed after the
  // run), or present but not listed (written by something else). Empty when the folder is whole.
  std::vector<std::string> problems;
  [[nodiscard]] bool ok() const { return problems.empty(); }
};

// Checks every file the manifest lists against its size and SHA-256, and that the folder holds no
// other file. Throws hdm::Error (read_manifest) when there is no readable manifest.
ManifestCheck verify_manifest(const std::string& folder);

}  // namespace hdm
