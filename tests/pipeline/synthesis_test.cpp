// hdm synth as a library call: the run plan's known ground forces, written beside the trial and checked
// end to end against the library's inverse dynamics.
#include "hdm/pipeline/synthesis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "support/test_support.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

SynthesisOptions run_options(int strides) {
  SynthesisOptions o;
  o.motion = "run";
  o.walk.strides = strides;
  return o;
}

// Inverse dynamics with the residual support (no floor, the unlimited pelvis residual carries every
// external force but gravity) must find the known ground force: m (a_com - g) of the plan.
TEST(Synthesis, RunResidualInverseDynamicsFindsTheKnownGroundForce) {
  const SynthesisResult r = synthesize(model(), run_options(2));
  ASSERT_TRUE(r.run.has_value());
  const RunPlan& plan = *r.run;
  IdOptions io;
  io.support = Support::Residual;
  io.step_check_every = 0;
  const IdResult id = inverse_dynamics(model(), Params{}, r.truth, io);
  ASSERT_EQ(id.steps(), r.truth.frames() - 1);
  // Step k (frame k to k + 1) changes the momentum by the force at frame k; the first 25 ms start
  // from the velocity the solver was given.
  const int skip = static_cast<int>(std::ceil(0.025 * r.truth.rate_hz));
  double sq = 0.0, sq_torque = 0.0, worst = 0.0, moment_sq = 0.0, res_z = 0.0, known_z = 0.0;
  int n = 0;
  for (int k = skip; k < id.steps(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    Vec3 known = Vec3::Zero(), moment = Vec3::Zero();
    const Vec3& pelvis = r.truth.poses[i].root_position_W;
    for (const ForcePlate& foot : plan.ground) {
      known += foot.force_W[i];
      if (foot.cop_W[i].allFinite())
        moment += (foot.cop_W[i] - pelvis).cross(foot.force_W[i]) + Vec3(0.0, 0.0, foot.free_moment_nm[i]);
    }
    const Vec3 residual = id.residual_force_W.row(k).transpose();
    const Vec3 residual_torque = id.residual_torque_W.row(k).transpose();
    const double e = (residual - known).norm();
    sq += e * e;
    worst = std::max(worst, e);
    sq_torque += (residual_torque - moment).squaredNorm();
    moment_sq += moment.squaredNorm();
    res_z += residual.z();
    known_z += known.z();
    ++n;
  }
  const double bw = plan.weight_n;
  const double rms_pct = 100.0 * std::sqrt(sq / n) / bw;
  std::printf("residual ID on the run (%d steps at %g Hz): residual force vs known ground force RMS %.2f %% BW, worst %.2f %% BW; "
              "mean vertical %.4f vs %.4f BW; residual torque about the pelvis vs the known ground moment RMS %.1f N m (moment RMS %.1f N m)\n",
              n, r.truth.rate_hz, rms_pct, 100.0 * worst / bw, res_z / n / bw, known_z / n / bw, std::sqrt(sq_torque / n),
              std::sqrt(moment_sq / n));
  // Most of it at touchdown and toe off, where the half-sine's slope jumps and the legs' joint angles
  // turn a corner (run_plan.h): a 120 Hz step there is first order (worst about 10 % BW).
  EXPECT_LT(rms_pct, 5.0);
  EXPECT_NEAR(res_z / n, known_z / n, 0.01 * bw);
}

TEST(Synthesis, RunWritesTheKnownGroundForcesBesideTheTrial) {
  const SynthesisOptions o = run_options(1);
  const SynthesisResult r = synthesize(model(), o);
  ASSERT_TRUE(r.run.has_value());
  const std::string dir = test::temp_dir("synth_run");
  const std::string out = dir + "/run.trc";
  write_synthesis(out, model(), r, o);
  const TimeSeriesTable t = read_sto(dir + "/run_true_grf.mot");
  ASSERT_EQ(t.rows(), r.truth.frames());
  for (const char* c : {"r_ground_force_vx", "r_ground_force_vy", "r_ground_force_vz", "r_ground_force_px", "r_ground_force_py",
                        "r_ground_force_pz", "r_ground_torque_x", "r_ground_torque_y", "r_ground_torque_z", "l_ground_force_vy"})
    EXPECT_TRUE(t.find(c).has_value()) << c;
  // Read back as plates (y up in the file): the same forces, centres of pressure and free moments.
  Diagnostics d;
  const std::vector<ForcePlate> feet = force_plates_from_grf_table(t, UpAxis::kAuto, d, "run_true_grf.mot");
  ASSERT_EQ(feet.size(), 2u);
  double force = 0.0, cop = 0.0, free = 0.0;
  for (std::size_t g = 0; g < 2; ++g) {
    for (std::size_t k = 0; k < feet[g].force_W.size(); ++k) {
      const ForcePlate& known = r.run->ground[g];
      force = std::max(force, (feet[g].force_W[k] - known.force_W[k]).norm());
      if (known.force_W[k].z() > 1.0) {
        cop = std::max(cop, (feet[g].cop_W[k] - known.cop_W[k]).norm());
        free = std::max(free, std::abs(feet[g].free_moment_nm[k] - known.free_moment_nm[k]));
      }
    }
  }
  EXPECT_LT(force, 1e-5 * r.run->weight_n);  // 9 significant digits
  EXPECT_LT(cop, 1e-6);
  EXPECT_LT(free, 1e-4);
  // The summary names the truth and the stance and flight times.
  const nlohmann::json j = synthesis_json(r, o, out);
  ASSERT_TRUE(j.contains("run"));
  EXPECT_EQ(j["run"]["truth_grf"], dir + "/run_true_grf.mot");
  ASSERT_EQ(j["run"]["stances"].size(), 2u);
  EXPECT_EQ(j["run"]["stances"][0]["foot"], "foot_r");
  EXPECT_EQ(j["run"]["stances"][1]["foot"], "foot_l");
  EXPECT_NEAR(j["run"]["stances"][0]["toe_off_s"].get<double>() - j["run"]["stances"][0]["touchdown_s"].get<double>(),
              r.run->timing.stance_s, 1e-12);
  EXPECT_EQ(j["run"]["flights"].size(), 3u);
  EXPECT_NE(synthesis_text(r, o, out).find("run_true_grf.mot"), std::string::npos);
}

// A .c3d keeps the known forces as its force plates: read back, per foot, the same force and centre of
// pressure, and the plates' vertical force over the whole trial sums to m (v_z(end) - v_z(start)) + m g T.
TEST(Synthesis, RunC3dCarriesTheKnownForcesAsForcePlates) {
  const SynthesisOptions o = run_options(1);
  const SynthesisResult r = synthesize(model(), o);
  ASSERT_TRUE(r.run.has_value());
  const std::string out = test::temp_dir("synth_run_c3d") + "/run.c3d";
  write_synthesis(out, model(), r, o);
  const Trial t = read_trial(out, ReadOptions{});
  ASSERT_EQ(t.force_plates.size(), 2u);
  const RunPlan& plan = *r.run;
  double force = 0.0, cop = 0.0, impulse_z = 0.0;
  for (std::size_t g = 0; g < 2; ++g) {
    ASSERT_EQ(t.force_plates[g].samples(), r.truth.frames());
    for (std::size_t k = 0; k < plan.ground[g].force_W.size(); ++k) {
      force = std::max(force, (t.force_plates[g].force_W[k] - plan.ground[g].force_W[k]).norm());
      if (plan.ground[g].force_W[k].z() > 20.0) cop = std::max(cop, (t.force_plates[g].cop_W[k] - plan.ground[g].cop_W[k]).norm());
      impulse_z += t.force_plates[g].force_W[k].z() * r.truth.dt();
    }
  }
  EXPECT_LT(force, 1e-3 * plan.weight_n);  // float storage
  EXPECT_LT(cop, 1e-3);
  // Trapezoid-free check: the plan starts and ends mid-flight, so the mean force over the trial is
  // the weight plus the momentum change over the trial time.
  const double T = (r.truth.frames() - 1) * r.truth.dt();
  const double dv = plan.com_velocity_W.back().z() - plan.com_velocity_W.front().z();
  EXPECT_NEAR(impulse_z, plan.mass_kg * dv + plan.weight_n * T, 0.002 * plan.weight_n * T);
}

TEST(Synthesis, RunRejectsPhysics) {
  SynthesisOptions o = run_options(1);
  o.physics = "residual";
  try {
    synthesize(model(), o);
    FAIL() << "--physics accepted with run";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--physics"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hdm
