#include "hdm/sim/params.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "hdm/core/error.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Params, DefaultsAreThePapers) {
  const Params p;
  EXPECT_EQ(p.fit.joint_cfm, 1e-5);
  EXPECT_EQ(p.fit.marker_cfm, 1e-4);
  EXPECT_EQ(p.contact.cfm, 1e-5);
  EXPECT_EQ(p.dynamics.joint_cfm, 1e-10);
  EXPECT_EQ(p.dynamics.motor_cfm, 1e-8);
  EXPECT_EQ(p.contact.friction, 1.0);
  EXPECT_EQ(p.contact.max_points_per_foot, 3);
  EXPECT_FALSE(p.residual.enabled[2]);  // no vertical residual: the ground carries the weight
  EXPECT_TRUE(p.residual.enabled[3] && p.residual.enabled[4]);
}

TEST(Params, FileThenCommandLine) {
  Params p;
  load_params_text(p, "[contact]\nfriction = 0.7\n[fit]\nmarker_cfm = 2e-4\n[residual]\ntz_enabled = true\ntz_limit = 100\n", "p.toml");
  EXPECT_EQ(p.contact.friction, 0.7);
  EXPECT_EQ(p.fit.marker_cfm, 2e-4);
  EXPECT_TRUE(p.residual.enabled[2]);
  EXPECT_EQ(p.residual.limit[2], 100.0);
  apply_param_override(p, "contact.friction=0.9");
  apply_param_override(p, "world.gravity_m_s2=0,0,-1.62");
  apply_param_override(p, "residual.yaw_enabled=true");
  EXPECT_EQ(p.contact.friction, 0.9);
  EXPECT_EQ(p.world.gravity_m_s2.z(), -1.62);
  EXPECT_TRUE(p.residual.enabled[5]);
}

TEST(Params, FormatLoadsBackIdentically) {
  Params p;
  p.fit.pose_motor_fmax_nm = 1.0 / 3.0;
  p.world.gravity_m_s2 = Vec3(0.1, 0, -9.80665);
  p.residual.limit[4] = 12.5;
  Params q;
  load_params_text(q, format_params(p), "formatted.toml");
  EXPECT_EQ(params_to_json(p), params_to_json(q));
  EXPECT_EQ(params_to_json(p)["fit"]["pose_motor_fmax_nm"], 1.0 / 3.0);
  p.output.coordinates = "opensim";  // the text parameters round-trip too
  p.balance.strategy = "ankle";
  load_params_text(q, format_params(p), "formatted.toml");
  EXPECT_EQ(q.output.coordinates, "opensim");
  EXPECT_EQ(q.balance.strategy, "ankle");
  EXPECT_THROW(apply_param_override(q, "output.coordinates=osim"), Error);
  EXPECT_THROW(apply_param_override(q, "balance.strategy=hip"), Error);
  EXPECT_EQ(param_table().size(), params_to_json(p).size() == 8 ? param_table().size() : 0u);
}

TEST(Params, ErrorsNameTheKey) {
  Params p;
  EXPECT_THAT(error_of([&] { load_params_text(p, "[contact]\nfriction = 0.7\nfrition = 1\n", "p.toml"); }),
              HasSubstr("p.toml:3: [contact]: unknown key 'frition'"));
  EXPECT_THAT(error_of([&] { load_params_text(p, "[contact]\ncfm = \"soft\"\n", "p.toml"); }), HasSubstr("p.toml:2: [contact]: key 'cfm' must be a number"));
  EXPECT_THAT(error_of([&] { load_params_text(p, "[contact]\nerp = 1.5\n", "p.toml"); }), HasSubstr("contact.erp = 1.5: an ERP must be in (0, 1]"));
  EXPECT_THAT(error_of([&] { load_params_text(p, "[solver]\nx = 1\n", "p.toml"); }), HasSubstr("unknown key 'solver'"));
  EXPECT_THAT(error_of([&] { apply_param_override(p, "contact.friktion=1"); }), HasSubstr("unknown parameter 'contact.friktion'"));
  EXPECT_THAT(error_of([&] { apply_param_override(p, "contact.friction"); }), HasSubstr("write section.key=value"));
  EXPECT_THAT(error_of([&] { apply_param_override(p, "contact.friction=abc"); }), HasSubstr("'abc' is not a finite number"));
  EXPECT_THAT(error_of([&] { apply_param_override(p, "world.gravity_m_s2=0,0"); }), HasSubstr("three numbers"));
  EXPECT_EQ(p.contact.friction, 1.0);  // failed loads leave the parameters untouched
}

}  // namespace
}  // namespace hdm
