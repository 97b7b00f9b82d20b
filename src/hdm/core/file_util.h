#pragma once
// Small file helpers shared by every writer.
#include <string>
#include <string_view>

namespace hdm {

// Writes the whole file atomically: to a fresh temporary file in the same folder first (named
// ".<name>.hdm-<pid>-<random>", created with O_EXCL | O_NOFOLLOW | O_CLOEXEC, so a file or symlink
// planted under a predictable name is never opened or written through), synced to disk, then renamed
// over path. A crash, a kill or a full disk never leaves a half-written result in place; a path that
// is a symlink is replaced by the new file, its target left alone. Throws hdm::Error naming the path
// on failure (the temporary file is removed).
void write_text_file(const std::string& path, std::string_view content);

// Reads a whole file; throws hdm::Error naming the path when it cannot be opened or is not a regular
// file of at most 2 GiB (read_input_file in input_file.h).
std::string read_text_file(const std::string& path);

// Lower-case extension without the dot ("c3d" for "a/b.C3D"), empty when there is none.
std::string file_extension(const std::string& path);

// The prefix of write_text_file's temporary files for `name` in its folder (".<name>.hdm-"; the pid
// and a random part follow), so a later run can recognise one left by a killed process.
std::string temporary_file_prefix(const std::string& name);

// `n` unpredictable characters [0-9a-z] from the kernel's random source.
std::string random_name_part(int n);

}  // namespace hdm
