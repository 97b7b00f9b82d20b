// Cost of one dense dWorldStep of the standing model (21 bodies, 20 joints, 48 motor axes, contacts),
// against a bare step of the same bodies and joints without motors, measured in the same run.
#include <benchmark/benchmark.h>

#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/sim/world.h"

namespace {

void BM_StandingStep(benchmark::State& state) {
  const hdm::BodyModel model = hdm::BodyModel::compile(hdm::default_model_spec());
  hdm::World world(model, hdm::Params{}, hdm::SimMode::kDynamics);
  world.set_pose(hdm::reference_pose(model));
  for (auto _ : state) world.step(1.0 / 120.0);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StandingStep);

void BM_StandingStepMotorsOff(benchmark::State& state) {
  const hdm::BodyModel model = hdm::BodyModel::compile(hdm::default_model_spec());
  hdm::World world(model, hdm::Params{}, hdm::SimMode::kDynamics);
  world.set_pose(hdm::reference_pose(model));
  world.set_all_motor_limits(0.0);
  for (auto _ : state) world.step(1.0 / 120.0);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StandingStepMotorsOff);

}  // namespace
