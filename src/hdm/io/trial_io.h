#pragma once
// Reading and writing whole trials by file extension: the one entry point the CLI and later stages use.
//
//   .c3d          markers, analog, force plates, events (c3d.h)
//   .trc          markers (trc.h)
//   .csv          markers, one row per frame, name_x,name_y,name_z columns (csv.h)
//   .mot / .sto   read: ground reaction forces in OpenSim's column sets (sto.h);
//                 write: the trial's force plates as an OpenSim GRF table
//   .amc / .bvh   read: virtual markers (the built-in body's cmu41 set) on the skeleton of a CMU ASF/AMC
//                 motion or of any BVH (model/skeleton_markers.h)
#include <string>

#include "hdm/io/axes.h"
#include "hdm/io/motion_data.h"

namespace hdm {

struct ReadOptions {
  UpAxis up = UpAxis::kAuto;  // which axis of the file is vertical (axes.h for the rules)
  bool strict = false;        // turn data warnings (gaps in headers, clamped counts, ...) into errors
  // .amc: its ASF skeleton ("" = found beside it, model/skeleton_markers.h), and its rate (AMC files
  // have none; CMU's are 120 Hz).
  std::string skeleton;
  double amc_rate_hz = 120.0;
};

struct WriteOptions {
  // Vertical axis of y/z-convertible outputs; kAuto = the format's convention (TRC and MOT: y for
  // OpenSim, C3D and CSV: z).
  UpAxis up = UpAxis::kAuto;
  // GRF .mot only: a plate whose vertical force is below this (N) is written as all zeros (force,
  // point and torque), as OpenSim's own GRF files do while a foot is in the air.
  double grf_min_force_n = 20.0;
};

// Reads a trial; the format comes from the extension. Throws hdm::Error naming the file and byte or
// line on bad input, or an unknown extension.
Trial read_trial(const std::string& path, const ReadOptions& options = {});

// Writes a trial; the format comes from the extension (.mot/.sto writes the force plates as GRF).
void write_trial(const std::string& path, const Trial& trial, const WriteOptions& options = {});

// True for the extensions read_trial and write_trial understand.
bool is_trial_extension(const std::string& extension);

}  // namespace hdm
