// hdm demo stand: the model stands on the ground holding its reference pose.
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/sim/stand.h"

namespace hdm::cli {

void register_demo_command(CLI::App& app) {
  auto* demo = app.add_subcommand("demo", "physics demonstrations that check the model set-up");
  demo->require_subcommand(1);

  struct StandOpts {
    ModelOptions model;
    ParamOptions params;
    StandOptions stand;
    bool json = false;
  };
  auto o = std::make_shared<StandOpts>();
  auto* stand = demo->add_subcommand("stand",
                                     "stand on the ground holding the reference pose with the pose motors; prints the total vertical "
                                     "ground force (N), the body weight (N) and the largest joint separation (m)");
  add_model_options(stand, o->model);
  add_param_options(stand, o->params);
  stand->add_option("--seconds", o->stand.seconds, "simulated time (s)")->capture_default_str()->check(CLI::Range(0.01, 600.0));
  stand->add_option("--dt", o->stand.dt_s, "time step (s)")->capture_default_str()->check(CLI::Range(1e-5, 0.05));
  stand->add_flag("--json", o->json, "print JSON: vertical_grf_n, weight_n, max_joint_separation_m, ...");
  stand->callback([o] {
    const BodyModel model = load_model(o->model);
    const Params params = load_params(o->params);
    Progress progress("stand", !o->json);
    const StandResult r = run_stand_demo(model, params, o->stand, [&](double f) { progress.update(f); });
    progress.done();
    if (o->json) {
      print_json({{"vertical_grf_n", r.vertical_grf_n},
                  {"weight_n", r.weight_n},
                  {"vertical_grf_over_weight", r.vertical_grf_n / r.weight_n},
                  {"max_joint_separation_m", r.max_joint_separation_m},
                  {"max_joint_separation_all_m", r.max_joint_separation_all_m},
                  {"grf_right_n", r.grf_right_n},
                  {"grf_left_n", r.grf_left_n},
                  {"com_drift_m", r.com_drift_m},
                  {"contact_points", r.contact_points},
                  {"steps", r.steps},
                  {"seconds", o->stand.seconds},
                  {"mass_kg", model.total_mass_kg()}});
      return;
    }
    fmt::print("standing {:.2f} s in {} steps of {:.4f} s, {:.1f} kg model, {} contact points\n", o->stand.seconds, r.steps, o->stand.dt_s,
               model.total_mass_kg(), r.contact_points);
    fmt::print("vertical ground force  {:9.2f} N  (right {:.2f} N, left {:.2f} N; mean over the settled second half)\n", r.vertical_grf_n,
               r.grf_right_n, r.grf_left_n);
    fmt::print("body weight            {:9.2f} N  (ratio {:.5f})\n", r.weight_n, r.vertical_grf_n / r.weight_n);
    fmt::print("largest joint separation {:.3e} m after settling ({:.3e} m while settling)\n", r.max_joint_separation_m,
               r.max_joint_separation_all_m);
    fmt::print("centre of mass drift   {:.4f} m\n", r.com_drift_m);
  });
}

}  // namespace hdm::cli
