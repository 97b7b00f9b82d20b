#pragma once
// Force-plate maths: from the plate's channels to the ground reaction in the world frame, and back.
// The conventions (which match BTK, ezc3d and OpenSim's C3DFileAdapter, and so OpenSim's std_walking
// tables) are written down in docs/io.md, "Force plates".
//
// Notation: P is the plate frame (axes from the corners, see ForcePlate), S the force sensor's origin,
// C the centre of the working surface. Per sample, the channels give the force F_P and the moment
// M_S_P about S, both in plate axes; everything is SI.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/rotation.h"
#include "hdm/io/motion_data.h"

namespace hdm {

// Columns are the plate's x, y, z axes in world coordinates: x along corner 2 -> corner 1, y along
// corner 4 -> corner 1 (made orthogonal to x), z = x × y. Corners numbered as C3D does (0-based here).
Mat3 plate_axes_from_corners(const std::array<Vec3, 4>& corners_W);

// Sets R_WP and centre_W from corners_W.
void set_plate_geometry(ForcePlate& plate);

// Limits a plate's corners must meet to be a plate (docs/io.md, "Force plates"): its centre within
// kMaxPlateDistanceM of the origin, every edge between kMinPlateEdgeM and kMaxPlateEdgeM, its area at
// least kMinPlateEdgeM², every corner within kMaxPlateWarp of the diagonal length off the plane of
// the others' fit.
inline constexpr double kMaxPlateDistanceM = 1000.0;
inline constexpr double kMinPlateEdgeM = 0.01;
inline constexpr double kMaxPlateEdgeM = 10.0;
inline constexpr double kMaxPlateWarp = 0.05;

// What is wrong with a plate's corners (m; "the centre (1e+10, 0, 0) m is more than 1000 m from
// the origin"), nullopt when they describe a plate.
std::optional<std::string> plate_corners_problem(const std::array<Vec3, 4>& corners_W);

// The vector from S to C in plate axes (m) for a C3D ORIGIN `origin_P` (m). C3D writers disagree on
// the direction of ORIGIN; as BTK and ezc3d do, an ORIGIN with positive z is taken as pointing from C
// to S and negated. Types 1 and 3 use only its z component (for type 3, x and y are the sensor
// offsets a and b instead).
Vec3 sensor_to_surface_P(const Vec3& origin_P, int type);

// The plate-frame wrench of one sample from its channels (SI: N, N·m, m) for C3D plate types 1-4.
// `channels` holds 6 values (8 for type 3) in FORCE_PLATFORM:CHANNEL order; `cal` is the type-4
// calibration matrix (6x6, applied to the channel vector), ignored for the other types.
void wrench_from_channels(int type, const double* channels, const Vec3& origin_P, const Eigen::MatrixXd& cal, Vec3& F_P, Vec3& M_S_P);

// Fills force_W, moment_W (about C), cop_W and free_moment_nm of `plate` from plate-frame samples.
// Needs R_WP, centre_W and origin_P set.
void set_plate_wrench(ForcePlate& plate, const std::vector<Vec3>& F_P, const std::vector<Vec3>& M_S_P);

// The inverse of set_plate_wrench, from force_W and moment_W: the plate-frame force and moment about S.
void plate_frame_wrench(const ForcePlate& plate, std::vector<Vec3>& F_P, std::vector<Vec3>& M_S_P);

// Centre of pressure and free moment of one world-frame sample: the point on the plane through
// `surface_W` with normal `normal_W` where the force's moment is parallel to the normal. Returns
// false (cop NaN) when the normal force is zero.
bool centre_of_pressure(const Vec3& force_W, const Vec3& moment_about_surface_W, const Vec3& surface_W, const Vec3& normal_W, Vec3& cop_W,
                        double& free_moment_nm);

// A plate given directly as force, point of application and torque per sample (a GRF .mot): type 0,
// no geometry. cop_W is the given point, free_moment_nm the torque's world-z component, and moment_W
// the moment about the world origin, point × force + torque (so torques with horizontal components,
// as some GRF files have, are kept).
ForcePlate force_plate_from_cop(const std::vector<Vec3>& force_W, const std::vector<Vec3>& point_W, const std::vector<Vec3>& torque_W,
                                double rate_hz);

// The plates as a scale: the summed vertical force (N) of a trial in which the subject stands still on
// them, when it is steady (its standard deviation at most `max_relative_sd` of its mean over the
// samples where every plate has a value) and above 50 N; nullopt otherwise, or with no plates.
std::optional<double> standing_weight_n(const std::vector<ForcePlate>& plates, double max_relative_sd = 0.03);

}  // namespace hdm
