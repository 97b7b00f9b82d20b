#pragma once
// A folder as a .tar.gz (POSIX ustar, gzip by zlib), for hdm view's "download the results folder".
#include <string>

namespace hdm::cli {

// gzip of a text; "" when zlib fails.
std::string gzipped(const std::string& text);

// Every regular file under `dir` (symlinks are not followed and not stored), by sorted path, under the
// top folder `top` of the archive, gzipped. Throws hdm::Error naming a file it cannot read or a path
// too long for ustar.
std::string tar_gz_folder(const std::string& dir, const std::string& top);

}  // namespace hdm::cli
