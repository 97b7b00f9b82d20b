#include "hdm/report/html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <string_view>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/version.h"

namespace hdm::report {
namespace {

// No '<' or '&' here, so the style element is also valid XML text.
constexpr std::string_view kStyle = R"(
*{box-sizing:border-box}
html{background:#eef0f3}
body{margin:0;color:#1d2025;font:15px/1.5 system-ui,-apple-system,'Segoe UI',Roboto,'Helvetica Neue',Arial,'Liberation Sans','DejaVu Sans',sans-serif}
.page{max-width:1100px;margin:0 auto;padding:28px 44px 20px;background:#fff;box-shadow:0 0 0 1px #dde1e6}
header h1{font-size:27px;line-height:1.25;font-weight:650;margin:0 0 4px}
header .subtitle{color:#5d636d;font-size:13.5px;margin:0}
nav.toc{margin:22px 0 6px;padding:12px 20px 14px;background:#f7f8fa;border:1px solid #e2e5e9;border-radius:6px}
nav.toc .toc-title{margin:0 0 6px;font-weight:600;font-size:13px;letter-spacing:.06em;text-transform:uppercase;color:#5d636d}
nav.toc ol{margin:0;padding:0;list-style:none;column-width:15em;column-gap:2.5em;font-size:14px}
nav.toc li{break-inside:avoid;padding:1px 0}
nav.toc li.toc-3,nav.toc li.toc-4,nav.toc li.toc-5,nav.toc li.toc-6{padding-left:1.1em;font-size:13px}
a{color:#0b5fae;text-decoration:none}
a:hover{text-decoration:underline}
section{margin-top:30px;padding-top:6px;border-top:1px solid #e2e5e9}
h2{font-size:21px;font-weight:650;margin:10px 0 10px}
h3{font-size:16.5px;font-weight:620;margin:20px 0 8px}
h4,h5,h6{font-size:15px;margin:16px 0 6px}
p{margin:8px 0;max-width:80ch}
figure.plot{margin:14px 0 18px}
figure.plot svg{display:block;max-width:100%;height:auto}
figure.plot figcaption{color:#5d636d;font-size:13px;margin-top:4px}
table{border-collapse:collapse;font-size:13.5px;margin:10px 0 16px}
th,td{padding:4px 14px 4px 10px;border-bottom:1px solid #e6e8eb;text-align:left;vertical-align:top}
thead th{background:#f3f5f7;border-bottom:1px solid #cfd4da;font-weight:600}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
table.kv th{background:none;border-bottom:1px solid #e6e8eb;color:#4a5059;font-weight:600;white-space:nowrap}
pre{margin:10px 0 16px;padding:10px 14px;background:#f7f8fa;border:1px solid #e2e5e9;border-radius:6px;overflow:auto;font:12.5px/1.45 ui-monospace,SFMono-Regular,Menlo,Consolas,'DejaVu Sans Mono',monospace}
div.alert{margin:10px 0;padding:8px 14px;background:#fde8e8;border-left:6px solid #C00000;border-radius:2px;font-size:15px}
div.alert ul{margin:6px 0 0 0;padding-left:20px}
ul.diagnostics{list-style:none;margin:10px 0;padding:0}
ul.diagnostics li{margin:4px 0;padding:6px 12px;background:#fff7e6;border-left:4px solid #E69F00;border-radius:2px;font-size:14px}
ul.diagnostics li.note{background:#f5f6f8;border-left-color:#b8bec7;color:#444a53}
ul.diagnostics li.warning{background:#fff0e8;border-left-color:#D55E00}
span.badge{display:inline-block;margin-right:8px;padding:0 6px;border-radius:3px;background:#D55E00;color:#fff;font-size:11.5px;font-weight:600;letter-spacing:.04em;text-transform:uppercase}
div.warnings{margin:12px 0;padding:8px 14px;background:#fff0e8;border-left:6px solid #D55E00;border-radius:2px;font-size:14.5px}
div.warnings ul{margin:6px 0 0 0;padding-left:20px}
div.warnings li{margin:3px 0}
p.diagnostics-none{padding:6px 12px;background:#eef8f3;border-left:4px solid #009E73;border-radius:2px;font-size:14px}
footer{margin-top:36px;padding-top:10px;border-top:1px solid #e2e5e9;color:#6a707a;font-size:12.5px}
footer p{margin:2px 0;max-width:none}
@media print{html{background:#fff}.page{box-shadow:none;max-width:none;padding:0}section{break-inside:auto}figure.plot{break-inside:avoid}}
)";

bool looks_numeric(const std::string& cell) {
  if (cell.empty()) return false;
  char* end = nullptr;
  std::strtod(cell.c_str(), &end);
  while (end && *end == ' ') ++end;
  return end && *end == '\0' && std::isspace(static_cast<unsigned char>(cell.front())) == 0;
}

// An anchor from heading text: lower-case ASCII letters and digits joined by '-'.
std::string slug(const std::string& text) {
  std::string out;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) && u < 0x80) {
      out += static_cast<char>(std::tolower(u));
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out.front()))) out = "s-" + out;
  if (out.back() == '-') out.pop_back();
  return out;
}

}  // namespace

Html::Html(std::string title) : title_(std::move(title)) {}

void Html::heading(const std::string& text, int level) {
  level = std::clamp(level, 2, 6);
  const std::string base = slug(text);
  std::string id = base;
  for (int k = 2; std::any_of(toc_.begin(), toc_.end(), [&](const TocEntry& e) { return e.id == id; }); ++k)
    id = fmt::format("{}-{}", base, k);
  toc_.push_back({id, text, level});
  blocks_.push_back({level, fmt::format(R"(<h{0} id="{1}">{2}</h{0}>)", level, id, escape(text))});
}

void Html::paragraph(const std::string& text) {
  blocks_.push_back({0, fmt::format("<p>{}</p>", escape(text))});
}

void Html::raw_svg(const std::string& svg, const std::string& caption) {
  if (svg.rfind("<svg", 0) != 0 || svg.size() < 11 || svg.compare(svg.size() - 6, 6, "</svg>") != 0)
    fail(
        "report: raw_svg was given text that is not one <svg> element (it starts with '{}'); pass the output of svg_line_plot, "
        "svg_bar_chart or svg_grid",
        escape(svg.substr(0, 20)));
  std::string html = "<figure class=\"plot\">" + svg;
  if (!caption.empty()) html += fmt::format("<figcaption>{}</figcaption>", escape(caption));
  blocks_.push_back({0, html + "</figure>"});
}

void Html::table(const Table& t) {
  std::size_t columns = t.headers.size();
  for (const auto& row : t.rows) columns = std::max(columns, row.size());
  std::string html = "<table>";
  if (!t.headers.empty()) {
    html += "<thead><tr>";
    for (std::size_t c = 0; c < columns; ++c) html += fmt::format("<th>{}</th>", c < t.headers.size() ? escape(t.headers[c]) : "");
    html += "</tr></thead>";
  }
  html += "<tbody>";
  for (const auto& row : t.rows) {
    html += "<tr>";
    for (std::size_t c = 0; c < columns; ++c) {
      const std::string cell = c < row.size() ? row[c] : "";
      html += looks_numeric(cell) ? fmt::format(R"(<td class="num">{}</td>)", escape(cell)) : fmt::format("<td>{}</td>", escape(cell));
    }
    html += "</tr>";
  }
  blocks_.push_back({0, html + "</tbody></table>"});
}

void Html::key_values(const std::vector<std::pair<std::string, std::string>>& items) {
  std::string html = R"(<table class="kv"><tbody>)";
  for (const auto& [key, value] : items) html += fmt::format("<tr><th scope=\"row\">{}</th><td>{}</td></tr>", escape(key), escape(value));
  blocks_.push_back({0, html + "</tbody></table>"});
}

void Html::preformatted(const std::string& text) {
  blocks_.push_back({0, fmt::format("<pre>{}</pre>", escape(text))});
}

void Html::diagnostics(const std::vector<std::string>& messages) {
  if (messages.empty()) {
    blocks_.push_back({0, R"(<p class="diagnostics-none">none</p>)"});
    return;
  }
  std::string html = R"(<ul class="diagnostics">)";
  for (const auto& m : messages) html += fmt::format("<li>{}</li>", escape(m));
  blocks_.push_back({0, html + "</ul>"});
}

void Html::diagnostics(const std::vector<std::string>& warnings, const std::vector<std::string>& notes) {
  if (warnings.empty() && notes.empty()) {
    blocks_.push_back({0, R"(<p class="diagnostics-none">none</p>)"});
    return;
  }
  std::string html = R"(<ul class="diagnostics">)";
  for (const auto& m : warnings) html += fmt::format(R"(<li class="warning"><span class="badge">warning</span>{}</li>)", escape(m));
  for (const auto& m : notes) html += fmt::format(R"(<li class="note">{}</li>)", escape(m));
  blocks_.push_back({0, html + "</ul>"});
}

void Html::warnings(const std::string& title, const std::vector<std::string>& lines) {
  std::string html = fmt::format(R"(<div class="warnings"><strong>{}</strong><ul>)", escape(title));
  for (const auto& l : lines) html += fmt::format("<li>{}</li>", escape(l));
  blocks_.push_back({0, html + "</ul></div>"});
}

void Html::alert(const std::string& title, const std::vector<std::string>& lines) {
  std::string html = fmt::format(R"(<div class="alert"><strong>{}</strong><ul>)", escape(title));
  for (const auto& l : lines) html += fmt::format("<li>{}</li>", escape(l));
  blocks_.push_back({0, html + "</ul></div>"});
}

void Html::footer(const std::string& text) {
  footer_lines_.push_back(text);
}

std::string Html::str() const {
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\" xmlns=\"http://www.w3.org/1999/xhtml\">\n<head>\n<meta charset=\"utf-8\"/>\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
  out += fmt::format("<meta name=\"generator\" content=\"hdm {}\"/>\n<title>{}</title>\n<style>{}</style>\n</head>\n", kVersion,
                     escape(title_), kStyle);
  out += "<body>\n<div class=\"page\">\n";
  out += fmt::format("<header><h1>{}</h1><p class=\"subtitle\">Human Dynamic Model analysis report · hdm {}</p></header>\n", escape(title_),
                     kVersion);
  if (!toc_.empty()) {
    out += "<nav class=\"toc\"><p class=\"toc-title\">Contents</p><ol>";
    for (const auto& e : toc_) out += fmt::format(R"(<li class="toc-{}"><a href="#{}">{}</a></li>)", e.level, e.id, escape(e.text));
    out += "</ol></nav>\n";
  }
  out += "<main>\n";
  bool in_section = false;
  for (const auto& b : blocks_) {
    if (b.heading_level == 2) {
      if (in_section) out += "</section>\n";
      out += "<section>\n";
      in_section = true;
    }
    out += b.html;
    out += '\n';
  }
  if (in_section) out += "</section>\n";
  out += "</main>\n<footer>";
  for (const auto& line : footer_lines_) out += fmt::format("<p>{}</p>", escape(line));
  out += fmt::format("<p>Generated by hdm {} (Human Dynamic Model). Self-contained: no scripts, no network resources.</p>", kVersion);
  out += "</footer>\n</div>\n</body>\n</html>\n";
  return out;
}

void Html::write(const std::string& path) const {
  write_text_file(path, str());
}

}  // namespace hdm::report
