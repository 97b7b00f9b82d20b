// Stick figures: well-formed SVG, one common scale for every panel, arrows with heads, bad sizes refused.
#include "hdm/report/stick_figure.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "hdm/core/error.h"
#include "report/xml_check.h"

namespace hdm::report {
namespace {

using ::testing::HasSubstr;

// A 1.8 m standing figure (a leg, a trunk, an arm) whose centre is at x = centre.
StickPanel figure(const std::string& title, double centre) {
  StickPanel p{title, {}, {}, centre};
  p.lines.push_back({centre, 0.0, centre, 0.9, "#D7191C", 3.0});
  p.lines.push_back({centre, 0.9, centre, 1.8, "#333", 3.0});
  p.lines.push_back({centre, 1.4, centre + 0.3, 1.0, "#1A9641", 3.0});
  p.arrows.push_back({centre, 0.0, centre, 0.5, "#0072B2", 2.0});
  return p;
}

TEST(StickFigures, PanelsShareOneScale) {
  const std::string svg = svg_stick_figures({figure("strike", 0.0), figure("mid-stance", 5.0), figure("NaN <", 2.0)}, 2, 200, 300, "views");
  EXPECT_EQ(test::xml_problem(svg), "");
  EXPECT_THAT(svg, HasSubstr("NaN &lt;"));
  EXPECT_THAT(svg, HasSubstr("marker-end=\"url(#stick-arrow)\""));
  EXPECT_THAT(svg, HasSubstr("width=\"400\" height=\"600\""));  // 2 columns, 2 rows
  // The trunk of the first two panels is drawn equally long (one scale): its y1 - y2 in pixels.
  const std::regex trunk(R"re(<line x1="[-0-9.]+" y1="([-0-9.]+)" x2="[-0-9.]+" y2="([-0-9.]+)" stroke="#333")re");
  std::vector<double> lengths;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), trunk); it != std::sregex_iterator(); ++it)
    lengths.push_back(std::stod((*it)[1]) - std::stod((*it)[2]));
  ASSERT_EQ(lengths.size(), 3u);
  EXPECT_NEAR(lengths[0], lengths[1], 0.11);
  EXPECT_GT(lengths[0], 100.0);  // 0.9 m fills a good part of a 300 px cell
  StickPanel bad = figure("bad", 0.0);
  bad.lines.push_back({std::nan(""), 0, 1, 1, "#000", 1});  // skipped, never drawn as 0
  EXPECT_EQ(test::xml_problem(svg_stick_figures({bad}, 1, 200, 300, "one")), "");
  EXPECT_THROW(svg_stick_figures({bad}, 0, 200, 300, "none"), hdm::Error);
  EXPECT_THROW(svg_stick_figures({bad}, 1, 0, 300, "none"), hdm::Error);
}

}  // namespace
}  // namespace hdm::report
