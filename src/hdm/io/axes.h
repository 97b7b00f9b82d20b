#pragma once
// Axis conventions at the file boundary (docs/io.md, "Axes").
//
// The internal world frame W has z up. Files are either z-up (C3D from Vicon, Qualisys, Motion
// Analysis; hdm's own CSV) or y-up (OpenSim TRC and MOT: x forward, y up, z to the subject's right).
// A y-up file frame F is mapped to W by the proper rotation of +90 degrees about x:
//
//     p_W = R_WF * p_F,   R_WF = [1 0 0; 0 0 -1; 0 1 0],   i.e. (x, y, z)_F -> (x, -z, y)_W
//
// so file y (up) becomes world z and file z (the subject's right when walking along +x) becomes world
// -y. det(R_WF) = +1: never a mirror. Writers of y-up formats apply the inverse, R_WF^T.
//
// Which axis is up: an explicit --up y|z wins; otherwise the force plates' surface normal (C3D);
// otherwise the file's metadata (C3D POINT:Y_SCREEN, hdm's
// `up` key in TRC/MOT/CSV headers); otherwise a guess from the markers (the axis along which the
// markers of one frame spread most, if clearly so); otherwise the format's convention (C3D and CSV: z,
// TRC and MOT: y). The choice and its reason are recorded in Trial::metadata["up_axis"].
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

struct MarkerData;
struct ForcePlate;
class Diagnostics;

enum class UpAxis { kAuto, kY, kZ };

std::string to_string(UpAxis up);
// "auto", "y" or "z" (case-insensitive); throws hdm::Error naming `where` otherwise.
UpAxis parse_up_axis(std::string_view text, std::string_view where = "--up");

// R_WF for a file whose up axis is `up` (kY or kZ; kAuto is an assertion failure).
Mat3 R_world_from_file(UpAxis up);

// Rotates marker positions (p -> R p; NaN stays NaN).
void rotate_markers(MarkerData& markers, const Mat3& R);
// Rotates a force plate's geometry and wrench into another frame (R maps old to new coordinates).
void rotate_force_plate(ForcePlate& plate, const Mat3& R);

// Guess from the markers, in file coordinates: the axis (y or z) along which the markers of a frame
// spread most, when it clearly exceeds the other two (median over frames, at least 1.5 times the next
// largest, at least 4 markers). nullopt when unsure; `reason` (optional) says why.
std::optional<UpAxis> guess_up_axis(const MarkerData& markers_F, std::string* reason = nullptr);

// The decision described above. `requested` is the user's choice; `from_metadata` what the file says
// (nullopt if nothing); `format_default` the format's convention. Writes the reason (for
// Trial::metadata) into `reason`.
UpAxis resolve_up_axis(UpAxis requested, std::optional<UpAxis> from_metadata, const MarkerData* markers_F, UpAxis format_default,
                       std::string& reason);

// The vertical the force plates define, in file coordinates: the surface normal from each plate's
// corners (R_WP's z column). A plate defines y or z when its normal is within kPlateNormalTolerance_deg
// of that axis; nullopt when there are no plates, a plate's normal is along neither (a wall or
// sloped plate) or the plates disagree. `reason` (optional) says what was found.
inline constexpr double kPlateNormalTolerance_deg = 10.0;
std::optional<UpAxis> up_axis_from_plates(const std::vector<ForcePlate>& plates_F, std::string* reason = nullptr);

// The decision for a file with force plates (C3D): when `requested` is auto and the plates define a
// vertical (up_axis_from_plates), the plates decide, since the floor they lie in is horizontal;
// when the markers' vertical (the metadata, else the guess from `markers_F`) says otherwise, a
// warning plates.vertical_disagrees naming `file` goes to `diagnostics`. Otherwise as above without
// a guess from the markers: the request, the metadata, the format's convention.
UpAxis resolve_up_axis(UpAxis requested, std::optional<UpAxis> from_metadata, const MarkerData* markers_F,
                       const std::vector<ForcePlate>& plates_F, UpAxis format_default, std::string& reason, Diagnostics& diagnostics,
                       const std::string& file);

}  // namespace hdm
