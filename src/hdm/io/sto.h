#pragma once
// OpenSim storage files, .mot and .sto (docs/io.md, "MOT/STO").
//
// A header of key=value lines (version=1, nRows, nColumns, inDegrees=yes|no, DataRate, ...; the old
// "datacolumns N" / "range a b" spelling too; a file without inDegrees that carries the old SIMM
// header is in degrees) up to `endheader`, a line of column labels whose first
// is time, then one row per sample. Values are kept as the file has them (TimeSeriesTable says whether
// its rotations are in degrees); NaN of any spelling and blank fields are NaN.
//
// Ground reaction forces are the one table hdm interprets: column sets
// <prefix>force_v{x,y,z} (N), <prefix>force_p{x,y,z} (m, the point of application, normally the COP)
// and <prefix>torque_{x,y,z} (N·m) per plate or foot, in the file's frame (OpenSim ground: y up).
#include <string>
#include <string_view>
#include <vector>

#include "hdm/io/axes.h"
#include "hdm/io/motion_data.h"
#include "hdm/io/trial_io.h"

namespace hdm {

TimeSeriesTable read_sto_text(std::string_view text, const std::string& name);
TimeSeriesTable read_sto(const std::string& path);

// Writes `table` with a version-1 header (name, version, nRows, nColumns, inDegrees, then the
// table's other metadata), tab-separated, 9 significant digits.
std::string sto_text(const TimeSeriesTable& table, const std::string& name);
void write_sto(const std::string& path, const TimeSeriesTable& table);

// The trial's force plates as an OpenSim GRF table, one column set per plate, 1-based:
// ground_force_<n>_vx/vy/vz (N), ground_force_<n>_px/py/pz (COP, m), ground_torque_<n>_x/y/z (the
// torque about the COP, N·m: the free moment about the plate's normal, so vertical for a level plate),
// expressed in a frame with `up` vertical (kY: OpenSim ground; kAuto means kY).
// Samples whose vertical force is below `min_force_n` (or whose COP is undefined) are written as
// zeros, as OpenSim's own GRF files are while a foot is in the air. Metadata records up=y|z.
TimeSeriesTable grf_table(const std::vector<ForcePlate>& plates, UpAxis up, double min_force_n);

// The column sets of a GRF table as type-0 force plates in the world frame. `up` is the table's
// vertical axis (kAuto: the table's `up` metadata, else y).
std::vector<ForcePlate> force_plates_from_grf_table(const TimeSeriesTable& table, UpAxis up, Diagnostics& diagnostics,
                                                    const std::string& name);

// read_sto + force_plates_from_grf_table as a trial (no markers); throws hdm::Error when the table has
// no GRF column sets.
Trial read_grf_trial(const std::string& path, const ReadOptions& options = {});
// The same for a table already read (`path` names it in messages).
Trial grf_trial_from_table(const TimeSeriesTable& table, const std::string& path, const ReadOptions& options = {});

}  // namespace hdm
