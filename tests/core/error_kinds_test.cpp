// The error kinds a caller can tell apart (core/error.h): a file that cannot be read is an InputError,
// a model or marker set that does not compile a ModelError, a diverging simulation a ConvergenceError;
// each is an hdm::Error with the library's message.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/body_model.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_file.h"
#include "hdm/sim/world.h"
#include "support/test_support.h"

namespace hdm {
namespace {

template <typename Kind, typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const Kind& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw another kind: " << e.what();
    return {};
  }
  ADD_FAILURE() << "did not throw";
  return {};
}

TEST(ErrorKinds, UnreadableTrialsAreInputErrorsNamingTheFile) {
  const std::string dir = test::temp_dir("error_kinds");
  EXPECT_NE(message_of<InputError>([&] { read_trial(dir + "/missing.c3d"); }).find("missing.c3d"), std::string::npos);
  EXPECT_NE(message_of<InputError>([&] { read_trial(dir + "/x.unknown"); }).find("unknown extension"), std::string::npos);
  const Trial no_plates;
  EXPECT_NE(message_of<InputError>([&] { write_trial(dir + "/x.mot", no_plates); }).find("no force plates"), std::string::npos);
  // Each kind is an hdm::Error, so callers that catch Error keep working.
  EXPECT_THROW(read_trial(dir + "/missing.trc"), Error);
}

TEST(ErrorKinds, ModelsThatDoNotCompileAreModelErrors) {
  ModelSpec empty = default_model_spec();
  empty.segments.clear();
  EXPECT_NE(message_of<ModelError>([&] { BodyModel::compile(empty); }).find("no segments"), std::string::npos);
  EXPECT_NE(message_of<ModelError>([&] { load_markerset("no-such-set"); }).find("built-in"), std::string::npos);
  EXPECT_NE(message_of<ModelError>([&] { parse_model("format = 3", "bad.toml"); }).find("bad.toml"), std::string::npos);
}

TEST(ErrorKinds, ADivergingWorldIsAConvergenceError) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  World world(model, Params{}, SimMode::kDynamics);
  Pose pose = reference_pose(model);
  world.set_pose(pose);
  // A finite force no solver can integrate: the state overflows within a few steps, which the world's
  // own check ("diverged") or one of ODE's internal checks ("invalid state") catches.
  const std::string message = message_of<ConvergenceError>([&] {
    for (int i = 0; i < 20; ++i) {
      world.add_force_at(0, Vec3(1e308, 0, 0), pose.root_position_W);
      world.step(0.01);
    }
  });
  EXPECT_TRUE(message.find("diverged") != std::string::npos || message.find("invalid state") != std::string::npos) << message;
}

}  // namespace
}  // namespace hdm
