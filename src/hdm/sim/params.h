#pragma once
// Every softness and strength of the simulation in one parameter set, with the paper's values as
// defaults, and the quality gate's limits. Loaded from a TOML file ([world], [contact], [fit], [dynamics], [residual], [quality], [output] sections, keys as
// listed by `hdm params show`) and overridden from the command line with --set section.key=value.
// Precedence: command line > parameter file > defaults.
//
// CFM is ODE's constraint force mixing: 0 is a rigid constraint, larger values make it a softer implicit
// spring (stiffness ERP / (h * CFM) for step h). ERP is the fraction of a constraint's error corrected
// per step.
#include <nlohmann/json_fwd.hpp>

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

struct Params {
  struct World {
    Vec3 gravity_m_s2{0.0, 0.0, -9.81};
    double erp = 0.2;
  } world;

  struct Contact {
    double cfm = 1e-5;
    double erp = 0.2;
    double friction = 1.0;         // Coulomb coefficient mu (the original HDM effectively used 0.01)
    int max_points_per_foot = 3;   // contact points kept per contact group (foot), chosen to span the
                                   // largest support area (the deepest, the farthest from it, then the
                                   // one making the largest triangle)
    double slip_m_s_per_n = 0.0;   // force-dependent slip (ODE dContactSlip): tangential speed per
                                   // newton of friction; 0 = the foot sticks until friction saturates
    double margin_m = 0.001;       // dynamics: a foot point this close above the floor already gets a
                                   // (touching) contact, so a foot placed on the floor does not first
                                   // fall into it
    // Dynamics: torque a contact point holds, per newton of its normal force (m), about the floor's
    // tangent axes (rolling: the pressure may sit this far from the point) and about the normal
    // (spinning: the free moment of the foot's area). 0 = a true point contact.
    double rolling_friction_m = 0.0;
    // Dynamics: with a stiffness > 0 each point is a spring-damper instead of cfm/erp: stiffness
    // k0 + k1 x depth (N/m; a pad that stiffens as it is loaded) and damping (N s/m), in physical units
    // that do not change with the frame rate.
    double stiffness_n_per_m = 0.0;
    double stiffening_n_per_m2 = 0.0;
    double damping_n_s_per_m = 0.0;
    double spinning_friction_m = 0.02;  // a heel or forefoot patch of a few cm: without it a foot on
                                        // one point cannot hold the free moment and the body spins
  } contact;

  // Pose fitting (paper §2.3): markers drag the body.
  struct Fit {
    double joint_cfm = 1e-5;          // internal joints
    double marker_cfm = 1e-4;         // marker-to-segment links
    double pose_motor_cfm = 1e-4;     // motors pulling each DOF towards its preferred angle
    double pose_motor_fmax_nm = 5.0;  // their force limit
    double pose_motor_time_s = 0.0;   // time constant of their pull (0: within one step)
    double pose_spring_nm_per_rad = 20.0;  // stiffness of the pose springs that replace those motors in the
                                           // shipped configuration (FitOptions::prior)
    double stop_cfm = 1e-5;           // joint range-of-motion stops
    double contact_friction = 1.0;    // Coulomb mu of the foot contacts while fitting; 0 lets the floor
                                      // only stop penetration (one solver row per contact instead of
                                      // three; CMU: marker RMS 3.97 instead of 4.12 mm, a few % faster)
  } fit;

  // Inverse dynamics and forward simulation (paper §2.4).
  struct Dynamics {
    double joint_cfm = 1e-10;
    double motor_cfm = 1e-8;
    double motor_fmax_nm = 1000.0;
    double stop_cfm = 1e-8;
    // Net joint torques a person can make, per kg of body mass: above them a recovered torque is a
    // warning naming the DOF and frames (the kinematics, the model or a constraint is wrong there).
    // Peak walking and running moments are about 1.5-3 N m/kg at hip, knee and ankle, 0.5 at the arms.
    double torque_bound_leg_nm_per_kg = 4.0;  // legs and trunk
    double torque_bound_arm_nm_per_kg = 1.5;  // clavicles, shoulders, elbows, wrists
    // The consistency replay (replay.h) holds each DOF on what inverse dynamics reached with a servo
    // of at most this torque: open loop, the loaded toes and feet buckle under prescribed ground
    // forces and round-off grows a hundredfold in a few frames. A servo this weak cannot hide a torque
    // that is wrong by more; what it carried is reported.
    double replay_servo_limit_nm = 1.0;
  } dynamics;

  // The 6-DOF residual joint between pelvis and world: forces along world x, y, z (N) and torques about
  // the pelvis's pitch (x), roll (y) and yaw (z) axes (N m). Only pitch and roll are on by default, and
  // limited, so the ground carries the body's weight.
  struct Residual {
    std::array<bool, 6> enabled{false, false, false, true, true, false};
    // 100 N m: the paper's bound for its jump (Fig. 4); its quiet weight shift (Fig. 8) needed 30.
    std::array<double, 6> limit{0.0, 0.0, 0.0, 100.0, 100.0, 0.0};  // N for 0-2, N m for 3-5
    double cfm = 1e-5;  // softness of a residual that must reach its target within a step (stiffness 0)
    // With a stiffness the residual is an implicit spring toward the target (force = stiffness x
    // error, plus a damping of stiffness x step), so a small pose error costs a small force and the
    // ground, not the residual, carries what it can. 0: a velocity servo with residual.cfm.
    double force_stiffness_n_per_m = 0.0;
    double torque_stiffness_nm_per_rad = 600.0;
    // Damping of the springs against the target's velocity (only with a stiffness > 0). Without it
    // the body, an inverted pendulum on its stance foot, drifts from the fitted tilt through small
    // errors of its angular momentum until the limit cannot hold it (CMU 02_01 without damping: fell
    // at 0.2 s; with 300 N m s/rad it follows the whole trial, docs/dynamics.md).
    double force_damping_n_s_per_m = 0.0;
    double torque_damping_nm_s_per_rad = 300.0;
  } residual;

  // What keeps the body upright in contact mode besides its feet (docs/dynamics.md, "Balance").
  struct Balance {
    // "residual": the pitch/roll springs of Params::residual at the pelvis (the paper's faux torques).
    // "ankle": the stance ankles turn the body toward its fitted tilt (the ankle strategy), and the
    // residual acts only on the tilt error beyond fallback_tilt_rad.
    std::string strategy = "residual";
    double time_constant_s = 0.1;     // the ankle strategy takes out a tilt error with this time constant
    double release_s = 0.1;           // a foot off the ground lets its ankle correction fade with this time constant
    double fallback_tilt_rad = 0.05;  // ankle strategy: the residual's dead band (rad of tilt error)
    double min_load_share = 0.05;     // a foot carrying less of the ground force than this share does not balance
  } balance;

  // The quality gate's plausibility limits (pipeline/quality.h): a result outside them is not
  // presented as one (exit code 3) unless --accept-poor. Good recordings sit far inside them (CMU,
  // Plug-in Gait, OpenSim gait: marker RMS 3-12 mm, GRF / weight 0.99-1.01, no sparse frames).
  struct Quality {
    int min_markers_matched = 8;                // model markers found among the trial's labels
    double min_markers_matched_fraction = 0.5;  // ... of those the marker set expects
    double max_marker_rms_mm = 50.0;            // pose fitting's marker RMS (the uncalibrated default model on
                                                // CMU 02_01: 35 mm; calibrated 3-12 mm; a camera outage: 90)
    double min_markers_present_fraction = 0.5;  // a frame with fewer of the matched markers present is sparse
    double max_sparse_frames_fraction = 0.1;    // share of sparse frames allowed
    double max_residual_at_limit_fraction = 0.25;  // share of steps with a residual DOF at its limit
    double min_grf_over_weight = 0.9;           // mean vertical ground force / weight, standing supports
    double max_grf_over_weight = 1.1;
    double max_power_mismatch_fraction = 0.05;  // joints' power identity, of the peak joint power
  } quality;

  struct Output {
    std::string coordinates = "hdm";  // angle and moment files: "hdm" (hdm's DOF) or "opensim" (OpenSim's
                                      // gait2392/Rajagopal coordinates; model/opensim_coordinates.h)
  } output;
};

// Names of the residual DOF, in Params::Residual order.
inline constexpr std::array<const char*, 6> kResidualDofNames{"tx", "ty", "tz", "pitch", "roll", "yaw"};

struct ParamInfo {
  std::string key;   // "section.name"
  std::string unit;  // "" when dimensionless
  std::string help;
};

// Every parameter with its unit and meaning, in file order.
const std::vector<ParamInfo>& param_table();

// Applies a TOML parameter file over `params`; unknown keys and wrong types are errors with line numbers.
void load_params_file(Params& params, const std::string& path);
void load_params_text(Params& params, std::string_view text, const std::string& name);
// Applies one "section.key=value" override (value: number, true/false, or x,y,z for vectors).
void apply_param_override(Params& params, std::string_view assignment);
// The TOML text of a parameter set (loadable by load_params_file).
std::string format_params(const Params& params);
// {"section": {"key": value, ...}, ...}
nlohmann::json params_to_json(const Params& params);
// Checks ranges (CFM >= 0, 0 < ERP <= 1, ...); throws hdm::Error naming the parameter.
void validate(const Params& params);

}  // namespace hdm
