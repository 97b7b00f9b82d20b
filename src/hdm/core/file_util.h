#pragma once
// Small file helpers shared by every writer.
#include <string>
#include <string_view>

namespace hdm {

// Writes the whole file atomically: to "path.tmp" first, then renamed over path, so a crash or a full
// disk never leaves a half-written result in place. Throws hdm::Error naming the path on failure.
void write_text_file(const std::string& path, std::string_view content);

// Reads a whole file; throws hdm::Error naming the path when it cannot be opened or is not a regular
// file of at most 2 GiB (read_input_file in input_file.h).
std::string read_text_file(const std::string& path);

// Lower-case extension without the dot ("c3d" for "a/b.C3D"), empty when there is none.
std::string file_extension(const std::string& path);

}  // namespace hdm
