#pragma once
// The in-memory motion data every reader produces and every writer consumes (docs/io.md).
//
// Units are converted at the reader boundary: positions in m, forces in N, moments in N·m, time in s,
// angles in rad. The world frame W is the project's internal frame (z up); files whose vertical axis
// is y are rotated into it by the proper rotation documented in axes.h. The only exception is
// TimeSeriesTable, a generic named-column table that keeps the file's values and says so (in_degrees,
// units), because a reader cannot know which columns of an arbitrary table are angles.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/core/rotation.h"

namespace hdm {

// Marker trajectories. Frame-major storage: sample (frame f, marker m) is at [f * markers() + m].
struct MarkerData {
  std::vector<std::string> labels;  // subject prefix ("TakeoMonday:") stripped
  std::string subject_prefix;       // the stripped prefix as the file spelled it, colon included ("" if none)
  double rate_hz = 0;
  std::int64_t first_frame = 1;   // the file's frame number of the first stored frame
  std::vector<Vec3> positions_W;  // m, world frame; NaN = missing, occluded or flagged invalid
  std::vector<double> residuals;  // m, same indexing; NaN where absent; may be empty (no residuals)

  [[nodiscard]] int frames() const;
  [[nodiscard]] int markers() const { return static_cast<int>(labels.size()); }
  [[nodiscard]] const Vec3& at(int frame, int marker) const;
  Vec3& at(int frame, int marker);
  [[nodiscard]] bool valid(int frame, int marker) const;                // all three coordinates finite
  [[nodiscard]] double residual(int frame, int marker) const;           // m, NaN when absent
  [[nodiscard]] std::optional<int> find(std::string_view label) const;  // exact label match
  // Time of stored frame `frame` (0-based) in s, frame / rate: the first stored frame is t = 0.
  [[nodiscard]] double time_s(int frame) const;
  // Capture time of the first stored frame, (first_frame - 1) / rate, in s.
  [[nodiscard]] double start_time_s() const;
  [[nodiscard]] double duration_s() const;  // (frames - 1) / rate, 0 for fewer than two frames
  // Allocates frames x markers samples, all NaN (residuals too when with_residuals).
  void resize(int frames, int markers, bool with_residuals);
};

// Per-marker gap statistics: a gap is a maximal run of consecutive missing frames.
struct MarkerGaps {
  int gaps = 0;            // number of runs
  int missing_frames = 0;  // frames missing in total
  int longest_gap = 0;     // frames in the longest run
};
MarkerGaps marker_gaps(const MarkerData& markers, int marker);

// Analog channels after the file's scale/offset, converted to SI where the unit is known (N·mm to
// N·m, mm to m, mV to V); `units` then names the SI unit ("N", "N.m", "m", "V"); unknown units are
// kept as the file had them.
struct AnalogData {
  std::vector<std::string> labels, units, descriptions;
  double rate_hz = 0;
  Eigen::MatrixXd values;  // samples x channels; sample s is at time s / rate_hz (0 = first marker frame)

  [[nodiscard]] int samples() const { return static_cast<int>(values.rows()); }
  [[nodiscard]] int channels() const { return static_cast<int>(values.cols()); }
  [[nodiscard]] std::optional<int> find(std::string_view label) const;
};

// A force plate and its ground reaction, per analog sample, in the world frame.
//
// Plate frame P (C3D convention): x from corner 2 to corner 1, y from corner 4 to corner 1, z = x × y
// (for most plates z points down into the floor). R_WP maps plate to world coordinates.
// force_W is the force the plate exerts on the subject (vertical component positive while loaded);
// moment_W is its moment about centre_W, the centre of the working surface (mean of the corners);
// cop_W is the centre of pressure on the surface plane (NaN when the normal force is exactly zero);
// free_moment_nm is the moment about the world vertical through the COP (the only moment left when
// the force is moved to the COP). See docs/io.md for the maths per plate type.
struct ForcePlate {
  int type = 2;                     // C3D FORCE_PLATFORM:TYPE (1-4); 0 = given as force/point/torque (GRF .mot)
  std::array<Vec3, 4> corners_W{};  // m, world frame, in the file's order
  Vec3 origin_P = Vec3::Zero();     // m, FORCE_PLATFORM:ORIGIN as the file stores it, plate frame
  Mat3 R_WP = Mat3::Identity();
  Vec3 centre_W = Vec3::Zero();  // m, mean of the corners
  std::vector<int> channels;     // 0-based analog channels the plate was computed from; empty if none
  Eigen::MatrixXd cal_matrix;    // type 4: the 6x6 calibration matrix applied to the channels
  double rate_hz = 0;

  std::vector<Vec3> force_W;           // N
  std::vector<Vec3> moment_W;          // N·m about centre_W
  std::vector<Vec3> cop_W;             // m
  std::vector<double> free_moment_nm;  // N·m about the world z axis through the COP

  [[nodiscard]] int samples() const { return static_cast<int>(force_W.size()); }
};

// A C3D EVENT entry (foot strike, foot off, ...).
struct Event {
  std::string label;    // "Foot Strike", "Foot Off", ...
  std::string context;  // "Left", "Right", "General", ...
  double time_s = 0;    // trial time: 0 = the first stored marker frame (same base as MarkerData::time_s)
  std::string description;
  std::string subject;
  int icon_id = 0;
};

// Points in a C3D file that are not markers: a vendor model's joint angles, forces, moments, powers
// (Vicon POINT:ANGLES, FORCES, MOMENTS, POWERS, SCALARS, REACTIONS). Same frame layout as MarkerData.
// Values are converted to SI by the declared unit (deg to rad, N·mm to N·m, ...); `units` names the
// unit after conversion. They are never rotated: they are in whatever frame the vendor model used.
struct DerivedPoints {
  std::vector<std::string> labels;
  std::vector<std::string> kinds;  // "angle", "force", "moment", "power", "scalar", "reaction"
  std::vector<std::string> units;
  std::vector<Vec3> values;  // frame-major, [frame * labels.size() + point]; NaN = invalid

  [[nodiscard]] int points() const { return static_cast<int>(labels.size()); }
  [[nodiscard]] std::optional<int> find(std::string_view label) const;
};

// A generic time-series table (OpenSim .sto/.mot): named columns, values as the file has them.
struct TimeSeriesTable {
  std::vector<std::string> columns;  // without the time column
  std::vector<std::string> units;    // one per column, "" when unknown
  std::vector<double> time_s;
  Eigen::MatrixXd values;                       // rows x columns
  bool in_degrees = false;                      // the file's inDegrees flag: its rotational columns are in degrees
  std::map<std::string, std::string> metadata;  // header key=value pairs (version, DataRate, ...)

  [[nodiscard]] int rows() const { return static_cast<int>(values.rows()); }
  [[nodiscard]] int cols() const { return static_cast<int>(values.cols()); }
  [[nodiscard]] std::optional<int> find(std::string_view column) const;
};

// One C3D parameter as stored in the file. Arrays are in C3D (Fortran) order: the first dimension
// varies fastest. Char arrays hold one string per column (dims[0] characters each, trailing blanks
// removed).
struct C3dParameter {
  std::string group, name, description;
  int type = 0;                      // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;             // empty for a scalar
  std::vector<double> numbers;       // numeric types: every element
  std::vector<std::string> strings;  // char type: every string
  std::int64_t byte_offset = 0;      // where the record starts in the file
  bool locked = false;
};

// A C3D group and its parameters as the file stored them (c3d.h), so that read -> write keeps what
// hdm does not interpret (Vicon's PROCESSING with the subject's mass, a vendor's own groups).
struct C3dGroup {
  std::string name, description;
  std::vector<C3dParameter> parameters;
};

// One recorded trial as read from any format.
struct Trial {
  std::string source_path;
  MarkerData markers;
  AnalogData analog;
  std::vector<ForcePlate> force_plates;
  std::vector<Event> events;
  DerivedPoints derived_points;
  std::map<std::string, std::string> metadata;  // format, units in the file, up axis and why, software, subject
  std::vector<C3dGroup> c3d_groups;             // a C3D file's groups as read, in file order; empty for other formats
  Diagnostics diagnostics;
};

}  // namespace hdm
