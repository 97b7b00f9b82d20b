// hdm analyze's gait outputs end to end on a synthetic walk: gait_cycle.csv and the summary.json keys
// the gait-report issue names, the console's last lines, and the report as Debian's headless
// Chromium parses it (the sections in the reader's order, the spatiotemporal table, the plots).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "report/xml_check.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// One analysis for the tests of this file.
const std::string& analysed_walk() {
  static const std::string dir = [] {
    const std::string d = test::temp_dir("gait_report_cli");
    const test::CliRun s = test::run_hdm("synth --motion walk --strides 4 -o " + d + "/walk.c3d", true);
    EXPECT_EQ(s.status, 0) << s.out;
    const test::CliRun a = test::run_hdm("analyze " + d + "/walk.c3d --mass 75 -o " + d + "/out", true);
    EXPECT_EQ(a.status, 0) << a.out;
    std::ofstream(d + "/console.txt") << a.out;
    return d;
  }();
  return dir;
}

TEST(GaitReportCli, GaitCycleCsvAndSummaryKeys) {
  const std::string dir = analysed_walk();
  const std::string csv = read(dir + "/out/gait_cycle.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "quantity,side,percent,mean,sd,n,unit");
  for (const char* row : {"\nknee_flexion_angle,left,0,", "\nknee_flexion_angle,right,100,", "\nankle_dorsiflexion_moment,left,50,",
                          "\nankle_joint_power,right,60,", "\ngrf_vertical,left,20,", "\npelvis_tilt_angle,right,0,"})
    EXPECT_THAT(csv, HasSubstr(row)) << row;

  const nlohmann::json s = nlohmann::json::parse(read(dir + "/out/summary.json"));
  ASSERT_TRUE(s.contains("spatiotemporal"));
  for (const char* side : {"left", "right", "both"})
    for (const char* key : {"speed_m_s", "cadence_steps_per_min", "stride_length_m", "step_length_m", "step_width_m", "stance_percent",
                            "double_support_percent"}) {
      const nlohmann::json& v = s["spatiotemporal"][side][key];
      ASSERT_TRUE(v.contains("mean") && v.contains("sd") && v.contains("n")) << side << " " << key;
      EXPECT_TRUE(v["mean"].is_number()) << side << " " << key;
      EXPECT_GE(v["n"].get<int>(), 1) << side << " " << key;
    }
  EXPECT_NEAR(s["spatiotemporal"]["both"]["cadence_steps_per_min"]["mean"].get<double>(), 120.0 / 1.1, 0.02 * 120.0 / 1.1);
  for (const char* side : {"left", "right"})
    for (const char* key : {"peak_knee_flexion_swing_deg", "peak_ankle_plantarflexor_moment_nm_per_kg", "peak_ankle_power_w_per_kg"}) {
      ASSERT_TRUE(s["peaks"][side].contains(key)) << side << " " << key;
      EXPECT_TRUE(s["peaks"][side][key]["mean"].is_number()) << side << " " << key;
    }
  // Peak knee flexion in swing of the built-in walk: its plan reaches about 60 degrees.
  EXPECT_GT(s["peaks"]["left"]["peak_knee_flexion_swing_deg"]["mean"].get<double>(), 45.0);
  EXPECT_FALSE(s["events"].empty());
  EXPECT_FALSE(s.contains("vendor_comparison"));  // a synthetic C3D holds no vendor outputs

  // The console ends with the gait numbers and the report's path.
  const std::string console = read(dir + "/console.txt");
  std::vector<std::string> lines;
  for (std::istringstream in(console); !in.eof();) {
    std::string line;
    std::getline(in, line);
    if (!line.empty()) lines.push_back(line);
  }
  ASSERT_GE(lines.size(), 2u);
  EXPECT_THAT(lines[lines.size() - 2], HasSubstr("gait (")) << console;
  EXPECT_THAT(lines[lines.size() - 2], HasSubstr("cadence 109.1 steps/min"));
  EXPECT_THAT(lines.back(), HasSubstr("report: "));
}

// Chromium's DOM of the report: sections in the reader's order, the summary's table and the plots.
TEST(GaitReportCli, ReportRendersInChromiumWithTheSectionsInOrder) {
  ASSERT_TRUE(std::filesystem::exists("/usr/bin/chromium")) << "Debian package chromium (scripts/install-deps.sh) is needed";
  const std::string dir = analysed_walk();
  const std::string script = test::source_dir() + "/scripts/render-report.sh";
  const std::string command = "'" + script + "' --dump-dom '" + dir + "/out/report.html' 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string dom;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) dom.append(buffer, n);
  ASSERT_EQ(pclose(pipe), 0) << dom.substr(0, 2000);
  std::size_t at = 0;
  for (const char* section : {"id=\"summary\"", "id=\"sagittal-plane-hip-knee-ankle\"", "id=\"ground-reaction-forces\"",
                              "id=\"frontal-and-transverse-planes\"", "id=\"trunk-and-upper-body\"", "id=\"the-body-at-key-events\"",
                              "id=\"strides\"", "id=\"every-dof-over-time\"", "id=\"diagnostics\"", "id=\"model-and-parameters\""}) {
    const std::size_t found = dom.find(section, at);
    ASSERT_NE(found, std::string::npos) << section << " missing or out of order";
    at = found;
  }
  for (const char* text : {"walking speed (m/s)", "cadence (steps/min)", "double support (% of stride)", "hip flexion moment",
                           "gait cycle (%)", "N·m/kg", "W/kg", "%BW", "foot strike (0%)", "anterior-posterior (+ forward, +y)"})
    EXPECT_THAT(dom, HasSubstr(text)) << text;
  // The page hdm wrote is well-formed XML (XHTML-compatible).
  EXPECT_EQ(report::test::xml_problem(read(dir + "/out/report.html")), "");
  // The summary comes before the first plot of the page.
  EXPECT_LT(dom.find("walking speed (m/s)"), dom.find("<svg"));
}

}  // namespace
}  // namespace hdm
