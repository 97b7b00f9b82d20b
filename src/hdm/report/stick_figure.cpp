#include "hdm/report/stick_figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "hdm/core/error.h"
#include "hdm/report/escape.h"

namespace hdm::report {

namespace {
std::string px(double v) { return fmt::format("{:.1f}", std::isfinite(v) ? v : 0.0); }
bool finite(const StickLine& l) { return std::isfinite(l.x0) && std::isfinite(l.y0) && std::isfinite(l.x1) && std::isfinite(l.y1); }
}  // namespace

std::string svg_stick_figures(const std::vector<StickPanel>& panels, int columns, int cell_width_px, int cell_height_px,
                              const std::string& title) {
  if (columns < 1 || cell_width_px <= 0 || cell_height_px <= 0)
    fail("report: stick figures need at least one column and positive cell sizes (got {} columns, {} x {} px)", columns, cell_width_px,
         cell_height_px);
  // One scale for all: the highest point and the widest reach from each panel's centre.
  double top = 1.0, half_width = 0.5;
  for (const StickPanel& p : panels)
    for (const auto* set : {&p.lines, &p.arrows})
      for (const StickLine& l : *set) {
        if (!finite(l)) continue;
        top = std::max({top, l.y0, l.y1});
        half_width = std::max({half_width, std::abs(l.x0 - p.centre_x), std::abs(l.x1 - p.centre_x)});
      }
  const double title_px = 18, margin = 8;
  const double scale =
      std::min((cell_height_px - title_px - 2 * margin) / (top + 0.05), (cell_width_px - 2 * margin) / (2.0 * half_width));
  const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns));
  const int width = columns * cell_width_px, height = std::max(1, rows) * cell_height_px;
  std::string out = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" class="hdm-plot" width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img" )"
      R"(aria-label="{2}" font-family="system-ui, Arial, 'DejaVu Sans', sans-serif"><title>{2}</title>)",
      width, height, escape(title));
  out += R"(<defs><marker id="stick-arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="6" markerHeight="6" orient="auto-start-reverse">)"
         R"(<path d="M0,0L10,5L0,10z" fill="#0072B2"/></marker></defs>)";
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const StickPanel& p = panels[i];
    const double ox = static_cast<double>(static_cast<int>(i) % columns) * cell_width_px;
    const double oy = static_cast<double>(static_cast<int>(i) / columns) * cell_height_px;
    const double floor_y = oy + cell_height_px - margin;
    const double cx = ox + 0.5 * cell_width_px;
    auto X = [&](double x) { return cx + (x - p.centre_x) * scale; };
    auto Y = [&](double y) { return floor_y - y * scale; };
    out += fmt::format(R"(<text x="{}" y="{}" font-size="12.5" font-weight="600" text-anchor="middle" fill="#222">{}</text>)", px(cx),
                       px(oy + 14), escape(p.title));
    out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#999" stroke-width="1.5"/>)", px(ox + margin), px(floor_y),
                       px(ox + cell_width_px - margin), px(floor_y));
    for (const StickLine& l : p.lines) {
      if (!finite(l)) continue;
      out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="{}" stroke-linecap="round"/>)", px(X(l.x0)),
                         px(Y(l.y0)), px(X(l.x1)), px(Y(l.y1)), l.colour, px(l.width_px));
    }
    for (const StickLine& l : p.arrows) {
      if (!finite(l)) continue;
      out += fmt::format(R"svg(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="{}" marker-end="url(#stick-arrow)"/>)svg",
                         px(X(l.x0)), px(Y(l.y0)), px(X(l.x1)), px(Y(l.y1)), l.colour, px(l.width_px));
    }
  }
  return out + "</svg>";
}

}  // namespace hdm::report
