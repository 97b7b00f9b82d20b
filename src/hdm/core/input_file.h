#pragma once
// Opening an input file safely: only a regular file (after following symlinks) of bounded size is
// read, so a FIFO cannot block the reader, a device (/dev/zero) cannot grow it without end and a
// directory gives a clear message. Every reader gets its bytes through read_input_file (read_text_file
// in file_util.h calls it).
#include <cstdint>
#include <string>

namespace hdm {

// The largest input file hdm reads (2 GiB). Real trials are well under 100 MB.
inline constexpr std::uint64_t kMaxInputFileBytes = std::uint64_t{2} << 30;

// Reads the whole file at `path`. Throws hdm::Error naming the path when it cannot be opened, is not
// a regular file ("is a FIFO, not a regular file"), is larger than kMaxInputFileBytes, or a read fails.
// Race-free: the file is opened non-blocking and checked with fstat on the open descriptor.
std::string read_input_file(const std::string& path);

}  // namespace hdm
