// One Google Benchmark per stage of the analysis, on the synthetic walk (the project makes it, so the
// benchmark needs no data): a pose-fitting step with the marker links folded (the shipped fit) and with
// a ball joint per marker (the paper's rows, the baseline), an inverse-dynamics step of the default
// support (one pass) and of its two-pass reference, and a whole calibration. Each reports frames (or
// calibrations) per second; compare the pairs within one run (docs/performance.md).
#include <benchmark/benchmark.h>

#include <span>

#include "hdm/calibrate/calibrate.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/model/default_model.h"
#include "hdm/synth/synthetic_trial.h"

namespace {

const hdm::BodyModel& model() {
  static const hdm::BodyModel m = hdm::BodyModel::compile(hdm::default_model_spec());
  return m;
}

const hdm::SyntheticTrial& walk() {
  static const hdm::SyntheticTrial t = hdm::synthesize_walk(model(), hdm::WalkOptions{});
  return t;
}

std::span<const hdm::Vec3> frame(int f) {
  const hdm::MarkerData& m = walk().markers;
  const auto n = static_cast<std::size_t>(m.markers());
  return {m.positions_W.data() + static_cast<std::size_t>(f) * n, n};
}

// Fitting steps over the walk, the fitter restarted (settled, not timed) when the walk runs out.
void fit_steps(benchmark::State& state, bool folded) {
  hdm::FitOptions o;
  o.fold_marker_links = folded;
  const hdm::MarkerData& m = walk().markers;
  auto fitter = std::make_unique<hdm::PoseFitter>(model(), hdm::Params{}, o, m.labels, m.rate_hz);
  fitter->start(frame(0));
  int f = 1;
  for (auto _ : state) {
    if (f == m.frames()) {
      state.PauseTiming();
      fitter = std::make_unique<hdm::PoseFitter>(model(), hdm::Params{}, o, m.labels, m.rate_hz);
      fitter->start(frame(0));
      f = 1;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(fitter->step(frame(f++)));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_FitStepFolded(benchmark::State& state) { fit_steps(state, true); }
void BM_FitStepBallJoints(benchmark::State& state) { fit_steps(state, false); }
BENCHMARK(BM_FitStepFolded);
BENCHMARK(BM_FitStepBallJoints);

// Inverse-dynamics steps of the default support over the walk's true poses.
void id_steps(benchmark::State& state, bool second_pass) {
  hdm::IdOptions o;
  o.distributed_second_pass = second_pass;
  o.step_check_every = 0;
  const hdm::PoseTrack& t = walk().truth;
  auto solver = std::make_unique<hdm::InverseDynamicsSolver>(model(), hdm::Params{}, o);
  solver->start(t.poses[0], t.poses[1], t.rate_hz);
  int k = 0;
  for (auto _ : state) {
    if (k + 1 == t.frames()) {
      state.PauseTiming();
      solver = std::make_unique<hdm::InverseDynamicsSolver>(model(), hdm::Params{}, o);
      solver->start(t.poses[0], t.poses[1], t.rate_hz);
      k = 0;
      state.ResumeTiming();
    }
    hdm::IdStepInput in;
    in.next = &t.poses[static_cast<std::size_t>(++k)];
    benchmark::DoNotOptimize(solver->step(in));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_IdStepDistributed(benchmark::State& state) { id_steps(state, false); }
void BM_IdStepDistributedTwoPasses(benchmark::State& state) { id_steps(state, true); }
BENCHMARK(BM_IdStepDistributed);
BENCHMARK(BM_IdStepDistributedTwoPasses);

// A whole calibration of the default body to the synthetic walk, on one core and on two.
void calibrate(benchmark::State& state) {
  hdm::CalibrationOptions o;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(hdm::calibrate_subject(hdm::default_model_spec(), walk().markers, nullptr, hdm::Params{}, o));
  state.counters["calibrations_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(calibrate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
