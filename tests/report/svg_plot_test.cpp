#include "hdm/report/svg_plot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>

#include "hdm/core/error.h"
#include "report/xml_check.h"

namespace hdm::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + what.size())) ++n;
  return n;
}

// No "nan" or "inf" in any number of the SVG (words like "information" would be allowed).
void expect_finite_numbers(const std::string& svg) {
  const std::regex bad(R"((^|[^a-zA-Z])(nan|inf)([^a-zA-Z]|$))", std::regex::icase);
  EXPECT_FALSE(std::regex_search(svg, bad)) << svg.substr(0, 2000);
}

// The d attributes of the stroked line paths (fill="none" with a stroke width of 1.6).
std::vector<std::string> line_paths(const std::string& svg) {
  std::vector<std::string> out;
  const std::regex path(R"re(<path d="([^"]*)" fill="none" stroke="[^"]*" stroke-width="1.6")re");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), path); it != std::sregex_iterator(); ++it) out.push_back((*it)[1]);
  return out;
}

LinePlot sine_plot(int n) {
  LinePlot p{"Knee flexion", "time (s)", "angle (deg)", {}, {}};
  Series s{"knee_r", {}, {}, ""};
  for (int i = 0; i < n; ++i) {
    s.x.push_back(i * 0.01);
    s.y.push_back(30 * std::sin(i * 0.05));
  }
  p.series.push_back(s);
  return p;
}

TEST(SvgLinePlot, IsWellFormedXmlWithTitleLabelsAndTicks) {
  const std::string svg = svg_line_plot(sine_plot(200));
  EXPECT_EQ(test::xml_problem(svg), "");
  EXPECT_THAT(svg, HasSubstr(R"(xmlns="http://www.w3.org/2000/svg")"));
  EXPECT_THAT(svg, HasSubstr(R"(width="640" height="300")"));
  EXPECT_THAT(svg, HasSubstr(">Knee flexion</text>"));
  EXPECT_THAT(svg, HasSubstr(">time (s)</text>"));
  EXPECT_THAT(svg, HasSubstr(">angle (deg)</text>"));
  EXPECT_THAT(svg, HasSubstr(">0.5</text>"));  // x tick
  EXPECT_THAT(svg, HasSubstr(">\xE2\x88\x92"
                             "20</text>"));  // y tick with a minus sign
  EXPECT_EQ(line_paths(svg).size(), 1u);
  EXPECT_THAT(svg, Not(HasSubstr(">knee_r</text>")));  // one series: no legend
  expect_finite_numbers(svg);
}

TEST(SvgLinePlot, EscapesText) {
  LinePlot p = sine_plot(10);
  p.title = R"(<b>"hip" & 'knee'</b>)";
  p.x_label = "t < 1 s";
  p.series[0].name = "a&b";
  p.series.push_back(Series{"<second>", {0, 1}, {1, 2}, ""});
  const std::string svg = svg_line_plot(p);
  EXPECT_EQ(test::xml_problem(svg), "");
  EXPECT_THAT(svg, HasSubstr("&lt;b&gt;&quot;hip&quot; &amp; &#39;knee&#39;&lt;/b&gt;"));
  EXPECT_THAT(svg, HasSubstr(">t &lt; 1 s</text>"));
  EXPECT_THAT(svg, HasSubstr(">a&amp;b</text>"));
  EXPECT_THAT(svg, HasSubstr(">&lt;second&gt;</text>"));
}

TEST(SvgLinePlot, NaNBreaksTheLineIntoSegments) {
  LinePlot p{"GRF", "time (s)", "force (N)", {}, {}};
  Series s{"left", {0, 1, 2, 3, 4, 5, 6, 7, 8}, {1, 2, 3, kNaN, kNaN, 4, 5, kNaN, 6}, ""};
  p.series.push_back(s);
  const std::string svg = svg_line_plot(p);
  const auto paths = line_paths(svg);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(count(paths[0], "M"), 2u) << paths[0];  // two line segments: 0-2 and 5-6
  EXPECT_EQ(count(paths[0], ","), 5u) << paths[0];  // five vertices: the NaNs are not drawn as anything
  EXPECT_THAT(svg, HasSubstr("h0"));                // the isolated last point is a dot
  expect_finite_numbers(svg);
  EXPECT_EQ(test::xml_problem(svg), "");
}

TEST(SvgLinePlot, InfinityAndNaNInXAlsoMakeGaps) {
  const double inf = std::numeric_limits<double>::infinity();
  LinePlot p{"t", "x", "y", {{"s", {0, 1, inf, 3, 4}, {0, 1, 2, 3, 4}, ""}, {"u", {0, kNaN, 2, 3}, {1, 1, 1, 1}, "dashed"}}, {}};
  const std::string svg = svg_line_plot(p);
  const auto paths = line_paths(svg);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(count(paths[0], "M"), 2u);
  EXPECT_EQ(count(paths[1], "M"), 1u);  // the lone first point is a dot, then one segment
  EXPECT_THAT(svg, HasSubstr("stroke-dasharray"));
  expect_finite_numbers(svg);
}

TEST(SvgLinePlot, DegenerateSeriesGiveFiniteOutput) {
  const std::vector<Series> cases = {
      {"empty", {}, {}, ""},
      {"constant", {0, 1, 2, 3}, {5, 5, 5, 5}, ""},
      {"zero", {0, 1, 2}, {0, 0, 0}, ""},
      {"all missing", {0, 1, 2}, {kNaN, kNaN, kNaN}, ""},
      {"single point", {2.5}, {7}, ""},
      {"same x", {1, 1, 1}, {1, 2, 3}, ""},
      {"huge", {0, 1}, {1e250, -1e250}, ""},
      {"tiny", {0, 1e-9}, {1e-12, 3e-12}, ""},
      {"beyond 1e300", {0, 1}, {1e308, -1e308}, "points"},
  };
  for (const auto& s : cases) {
    const std::string svg = svg_line_plot(LinePlot{s.name, "x", "y", {s}, {{0.5, 1.5}}});
    EXPECT_EQ(test::xml_problem(svg), "") << s.name;
    expect_finite_numbers(svg);
    if (s.name == "empty" || s.name == "all missing" || s.name == "beyond 1e300") {
      EXPECT_THAT(svg, HasSubstr(">no data</text>")) << s.name;
    }
    if (s.name == "single point") {
      EXPECT_THAT(svg, HasSubstr("h0")) << "a single point is drawn as a dot";
    }
  }
  const std::string none = svg_line_plot(LinePlot{"nothing", "", "", {}, {}});
  EXPECT_THAT(none, HasSubstr(">no data</text>"));
  expect_finite_numbers(none);
}

TEST(SvgLinePlot, HugeAndTinyValuesGetShortTickLabels) {
  const std::string tiny = svg_line_plot(LinePlot{"", "x", "y", {{"s", {0, 1}, {0, 4e-4}, ""}}, {}});
  EXPECT_THAT(tiny, HasSubstr(">1e\xE2\x88\x92"
                              "4</text>"));
  const std::string large = svg_line_plot(LinePlot{"", "x", "y", {{"s", {0, 1}, {0, 12000}, ""}}, {}}, 640, 500);
  EXPECT_THAT(large, HasSubstr(">12000</text>"));
}

TEST(SvgLinePlot, ManyPointsAreDecimatedPerPixelColumn) {
  LinePlot p = sine_plot(10000);
  p.series[0].y[5000] = 1000;  // a spike must survive the decimation
  const std::string svg = svg_line_plot(p);
  EXPECT_LT(svg.size(), 40000u);
  const auto paths = line_paths(svg);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_LT(count(paths[0], ","), 4u * 640u);
  // The spike sets the top of the axis (1000 is a multiple of the step), so a vertex lies on the top.
  const std::regex top_tick(R"re(y="([0-9.]+)"[^>]*>1000</text>)re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, top_tick));
  EXPECT_THAT(paths[0], HasSubstr("," + m[1].str())) << "spike vertex at y=" << m[1];
  expect_finite_numbers(svg);
}

TEST(SvgLinePlot, LegendAndDistinctColoursForSeveralSeries) {
  LinePlot p{"Vertical GRF", "time (s)", "force (N)", {}, {{0.1, 0.6}}};
  p.series.push_back({"left foot", {0, 1}, {0, 700}, ""});
  p.series.push_back({"right foot", {0, 1}, {700, 0}, ""});
  p.series.push_back({"plate 1", {0, 1}, {10, 690}, "dashed"});
  p.series.push_back({"", {0, 1}, {5, 5}, "points"});
  const std::string svg = svg_line_plot(p);
  EXPECT_EQ(test::xml_problem(svg), "");
  for (const char* name : {"left foot", "right foot", "plate 1", "series 4"})
    EXPECT_THAT(svg, HasSubstr(std::string(">") + name + "</text>"));
  for (std::size_t i = 0; i < 4; ++i) EXPECT_THAT(svg, HasSubstr("stroke=\"" + palette()[i] + "\""));
  EXPECT_THAT(svg, HasSubstr("<rect"));  // the shaded stance phase
}

TEST(SvgLinePlot, MismatchedLengthsNameTheSeries) {
  LinePlot p{"Hip", "", "", {{"hip_r", {0, 1, 2}, {0, 1}, ""}}, {}};
  try {
    svg_line_plot(p);
    FAIL() << "expected hdm::Error";
  } catch (const hdm::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'hip_r'"));
    EXPECT_THAT(e.what(), HasSubstr("'Hip'"));
    EXPECT_THAT(e.what(), HasSubstr("3 x values and 2 y values"));
  }
}

// A gait-cycle plot: a mean with its +-SD band, a fixed 0..100 x range, an explicit colour and two
// foot-off markers whose labels stack.
TEST(SvgLinePlot, BandsMarkersColoursAndAFixedXRange) {
  LinePlot p{"knee flexion angle", "gait cycle (%)", "deg"};
  p.x_min = 0;
  p.x_max = 100;
  Series s{"left", {}, {}, "", "#D7191C"};
  for (int i = 10; i <= 90; ++i) {
    s.x.push_back(i);
    s.y.push_back(30 + 20 * std::sin(i * 0.06));
    s.band_low.push_back(s.y.back() - 5);
    s.band_high.push_back(i == 50 ? kNaN : s.y.back() + 5);  // a gap splits the band in two
  }
  p.series.push_back(s);
  p.markers = {{62.0, "#D7191C", "FO"}, {63.0, "#1A9641", "FO"}, {150.0, "", "outside"}};
  const std::string svg = svg_line_plot(p, 400, 260);
  EXPECT_EQ(test::xml_problem(svg), "");
  expect_finite_numbers(svg);
  EXPECT_THAT(svg, HasSubstr("stroke=\"#D7191C\" stroke-width=\"1.6\""));  // the series' own colour
  EXPECT_EQ(count(svg, "fill-opacity=\"0.18\""), 1u);                      // one band path ...
  const std::size_t band = svg.find("fill-opacity=\"0.18\"");
  const std::size_t band_start = svg.rfind("<path d=\"", band);
  EXPECT_EQ(count(svg.substr(band_start, band - band_start), "Z"), 2u);  // ... of two closed parts
  EXPECT_EQ(count(svg, "stroke-dasharray=\"3 3\""), 2u);                 // the third marker is off the axis
  EXPECT_EQ(count(svg, ">FO</text>"), 2u);
  EXPECT_THAT(svg, Not(HasSubstr("outside")));
  // The x axis spans the fixed range although the data stop at 10 and 90.
  EXPECT_THAT(svg, HasSubstr(">0</text>"));
  EXPECT_THAT(svg, HasSubstr(">100</text>"));
  // A band that does not match its series is refused, naming it.
  p.series[0].band_low.pop_back();
  EXPECT_THROW(svg_line_plot(p), hdm::Error);
}

TEST(SvgBarChart, NegativeBarsGoBelowZero) {
  BarChart c{"Joint work", "work (J)", {"hip", "knee", "ankle"}, {"positive", "negative"}, {{12, 3, 25}, {-4, -18, -6}}};
  const std::string svg = svg_bar_chart(c);
  EXPECT_EQ(test::xml_problem(svg), "");
  expect_finite_numbers(svg);
  EXPECT_THAT(svg, HasSubstr(">positive</text>"));
  EXPECT_THAT(svg, HasSubstr(">knee</text>"));
  // Find the zero baseline (the tick labelled 0) and check bars on both sides of it.
  const std::regex zero_tick(R"re(y="([0-9.]+)"[^>]*>0</text>)re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, zero_tick));
  const double y0 = std::stod(m[1]);
  const std::regex bar(R"re(<rect x="[0-9.]+" y="([0-9.]+)" width="[0-9.]+" height="([0-9.]+)" fill="([^"]+)"><title>([^<]*)</title>)re");
  int above = 0, below = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bar); it != std::sregex_iterator(); ++it) {
    const double y = std::stod((*it)[1]), h = std::stod((*it)[2]);
    if ((*it)[3] == palette()[0]) {
      EXPECT_NEAR(y + h, y0, 0.11) << (*it)[4];  // positive: ends at zero
      ++above;
    } else {
      EXPECT_NEAR(y, y0, 0.11) << (*it)[4];  // negative: starts at zero
      ++below;
    }
  }
  EXPECT_EQ(above, 3);
  EXPECT_EQ(below, 3);
  EXPECT_THAT(svg, HasSubstr("<title>knee negative: -18</title>"));
}

TEST(SvgBarChart, DegenerateChartsAreFinite) {
  for (const BarChart& c :
       {BarChart{"empty", "J", {}, {}, {}}, BarChart{"zeros", "J", {"a", "b"}, {"w"}, {{0, 0}}},
        BarChart{"missing", "J", {"a"}, {"w"}, {{kNaN}}},
        BarChart{
            "long labels", "J", {"left_hip_flexion_extension", "left_knee", "right_ankle_plantarflexion"}, {"w"}, {{1e-5, -3e-5, 2e-5}}}}) {
    const std::string svg = svg_bar_chart(c);
    EXPECT_EQ(test::xml_problem(svg), "") << c.title;
    expect_finite_numbers(svg);
  }
}

TEST(SvgBarChart, ShapeMismatchNamesTheChart) {
  EXPECT_THROW(svg_bar_chart(BarChart{"Work", "J", {"a", "b"}, {"w"}, {{1}}}), hdm::Error);
  try {
    svg_bar_chart(BarChart{"Work", "J", {"a"}, {"pos", "neg"}, {{1}}});
    FAIL();
  } catch (const hdm::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'Work'"));
  }
}

TEST(SvgGrid, LaysOutCellsAsNestedSvgs) {
  std::vector<LinePlot> plots;
  for (int i = 0; i < 10; ++i) {
    LinePlot p = sine_plot(100);
    p.title = "joint " + std::to_string(i);
    plots.push_back(p);
  }
  const std::string svg = svg_grid(plots, 4, 260, 170);
  EXPECT_EQ(test::xml_problem(svg), "");
  EXPECT_THAT(svg, HasSubstr(R"(width="1040" height="510")"));  // 4 columns, 3 rows
  EXPECT_EQ(count(svg, "<svg"), 11u);
  EXPECT_THAT(svg, HasSubstr(R"(<svg x="260" y="340" width="260" height="170">)"));  // plot 10
  EXPECT_THAT(svg, HasSubstr(">joint 9</text>"));
  expect_finite_numbers(svg);
  const std::string empty = svg_grid({}, 0, 10, 10);
  EXPECT_EQ(test::xml_problem(empty), "");
  expect_finite_numbers(empty);
}

}  // namespace
}  // namespace hdm::report
