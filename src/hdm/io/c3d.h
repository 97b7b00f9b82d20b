#pragma once
// C3D reader and writer (https://www.c3d.org/; docs/io.md, "C3D").
//
// Reads the header and the whole parameter section (every parameter type, multi-dimensional arrays,
// label lists continued in LABELS2, LABELS3, ...), Intel, DEC and SGI/MIPS processor formats, integer
// and float storage, POINT:SCALE/UNITS/RATE, TRIAL:ACTUAL_START_FIELD/END_FIELD for long trials,
// ANALOG:RATE/SCALE/OFFSET/GEN_SCALE/FORMAT/USED/LABELS/UNITS, FORCE_PLATFORM types 1-4
// (CORNERS, ORIGIN, CHANNEL, CAL_MATRIX) and the EVENT group.
//
// Bad input never crashes or hangs and never allocates what a header claims without the bytes to back
// it: every count is checked against the file's size first. Errors are hdm::Error naming the file and
// the byte offset.
//
// The writer produces Intel, DEC or SGI/MIPS C3D with float or integer storage (POINT:UNITS "mm").
// It owns POINT, ANALOG, FORCE_PLATFORM, TRIAL and EVENT, which it writes from the trial; every other
// group of Trial::c3d_groups (a file's PROCESSING, vendor groups) is copied as read, and in the
// SUBJECTS and MANUFACTURER groups it writes, the parameters it does not set are kept.
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hdm/io/motion_data.h"
#include "hdm/io/trial_io.h"

namespace hdm {

// The header and parameter section of a C3D file, decoded but not interpreted.
struct C3dParameters {
  int processor = 84;  // 84 Intel, 85 DEC, 86 SGI/MIPS
  int header_points = 0, header_analog_per_frame_total = 0, header_first_frame = 0, header_last_frame = 0;
  int header_data_block = 0, header_analog_samples_per_frame = 0;
  double header_scale = 0, header_rate_hz = 0;
  std::vector<C3dParameter> parameters;
  // (name, description) of every group record, in file order.
  std::vector<std::pair<std::string, std::string>> groups;

  [[nodiscard]] const C3dParameter* find(std::string_view group, std::string_view name) const;
};

// Decodes the header and parameters only (for `hdm info --parameters`). Throws hdm::Error naming
// `name` and the byte offset on malformed input.
C3dParameters read_c3d_parameters(std::span<const std::uint8_t> bytes, const std::string& name);

// Reads a whole trial from C3D bytes; `name` is used in messages and Trial::source_path.
Trial read_c3d_bytes(std::span<const std::uint8_t> bytes, const std::string& name, const ReadOptions& options = {});
Trial read_c3d(const std::string& path, const ReadOptions& options = {});

struct C3dWriteOptions {
  int processor = 84;    // 84 Intel, 85 DEC (VAX floats), 86 SGI/MIPS (big-endian)
  bool integer = false;  // 16-bit integer storage (positive POINT:SCALE, per-channel ANALOG:SCALE)
};

// Encodes a trial as C3D (default Intel float). Markers go out in mm; analog channels in the trial's
// (SI) units with scale 1 and offset 0 (integer storage: a per-channel scale that fits the largest
// value in 16 bits); force plates as type 2, reusing the trial's channels when they are a type-2
// plate's N and N.m channels, otherwise with six new channels computed from force_W and moment_W.
// Throws hdm::Error when the trial cannot be represented (analog rate not a whole multiple of the
// marker rate, force plates without geometry, more than 65535 points, ...).
std::vector<std::uint8_t> c3d_bytes(const Trial& trial, const C3dWriteOptions& options = {});
void write_c3d(const std::string& path, const Trial& trial, const C3dWriteOptions& options = {});

}  // namespace hdm
