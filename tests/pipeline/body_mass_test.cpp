// Where the body mass comes from: --mass beats the file's record; the static trial's plates check it.
#include "hdm/pipeline/body_mass.h"

#include <gtest/gtest.h>

namespace hdm {
namespace {

Trial standing_on_plates(double weight_n) {
  Trial t;
  ForcePlate p;
  for (int k = 0; k < 100; ++k) p.force_W.emplace_back(0.0, 0.0, weight_n + (k % 2 ? 1.0 : -1.0));
  t.force_plates.push_back(p);
  return t;
}

TEST(BodyMass, GivenBeatsTheFileAndTheFileBeatsTheVolumes) {
  Trial motion;
  EXPECT_EQ(choose_body_mass(std::nullopt, motion, nullptr, 9.81).source, "volumes");
  EXPECT_FALSE(choose_body_mass(std::nullopt, motion, nullptr, 9.81).mass_kg.has_value());
  motion.metadata["subject_mass_kg"] = "61.5";
  const BodyMass file = choose_body_mass(std::nullopt, motion, nullptr, 9.81);
  EXPECT_EQ(file.source, "file");
  EXPECT_DOUBLE_EQ(file.mass_kg.value_or(0.0), 61.5);
  const BodyMass given = choose_body_mass(70.0, motion, nullptr, 9.81);
  EXPECT_EQ(given.source, "given");
  EXPECT_DOUBLE_EQ(given.mass_kg.value_or(0.0), 70.0);
  motion.metadata["subject_mass_kg"] = "not a number";
  EXPECT_EQ(choose_body_mass(std::nullopt, motion, nullptr, 9.81).source, "volumes");
}

TEST(BodyMass, TheStaticTrialsPlatesWeighTheSubject) {
  const Trial motion, still = standing_on_plates(70.0 * 9.81);
  const BodyMass m = choose_body_mass(72.0, motion, &still, 9.81);
  EXPECT_NEAR(m.static_plates_kg.value_or(0.0), 70.0, 1e-9);
  Diagnostics off;
  report_body_mass(m, 72.0, off);  // 2.8% off
  ASSERT_EQ(off.items().size(), 1u);
  EXPECT_EQ(off.items()[0].code, "body_mass_vs_plates");
  EXPECT_EQ(off.items()[0].severity, Severity::kWarning);
  Diagnostics close;
  report_body_mass(m, 70.5, close);  // 0.7% off: a note
  ASSERT_EQ(close.items().size(), 1u);
  EXPECT_EQ(close.items()[0].severity, Severity::kInfo);
  EXPECT_FALSE(choose_body_mass(72.0, motion, nullptr, 9.81).static_plates_kg.has_value());
}

}  // namespace
}  // namespace hdm
