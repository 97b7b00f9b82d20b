#pragma once
// The self-contained HTML report (report.html): one file with inline CSS and inline SVG plots, no
// script, no network, no external font, readable offline and printable. Html is a builder: headings
// become sections and entries of the table of contents at the top; everything given as text is
// escaped; the footer names the hdm version. The document is also well-formed XML (XHTML-compatible).
#include <string>
#include <utility>
#include <vector>

#include "hdm/report/escape.h"

namespace hdm::report {

struct Table {
  std::vector<std::string> headers;
  std::vector<std::vector<std::string>> rows;  // cells that read as numbers are right-aligned
};

class Html {
 public:
  explicit Html(std::string title);

  // Level 2 starts a new section, levels 3-6 subsections (clamped to 2..6; the page title is h1).
  // Each heading gets a unique anchor from its text and an entry in the table of contents.
  void heading(const std::string& text, int level = 2);
  void paragraph(const std::string& text);
  // An <svg> element from svg_plot.h, inserted as is; throws hdm::Error when svg is not one.
  void raw_svg(const std::string& svg, const std::string& caption = "");
  void table(const Table& table);
  void key_values(const std::vector<std::pair<std::string, std::string>>& items);
  void preformatted(const std::string& text);  // e.g. the parameter TOML
  // Non-fatal problems, highlighted; "none" when the list is empty.
  void diagnostics(const std::vector<std::string>& messages);
  // Warnings and notes apart: each warning marked "warning" in red-orange, then the notes in grey;
  // "none" when both are empty.
  void diagnostics(const std::vector<std::string>& warnings, const std::vector<std::string>& notes);
  // The warnings that matter most, in a box styled as a warning (orange-red), under a title.
  void warnings(const std::string& title, const std::vector<std::string>& lines);
  // A red box that cannot be missed: a title and one line per item (e.g. a result that failed the
  // quality gate and was written anyway).
  void alert(const std::string& title, const std::vector<std::string>& lines);
  // A line added to the footer (e.g. the command line); the footer always names the hdm version.
  void footer(const std::string& text);

  std::string str() const;  // the whole document
  // Atomic write (file_util.h); throws hdm::Error naming the path on failure.
  void write(const std::string& path) const;

 private:
  struct Block {
    int heading_level = 0;  // 0 for content
    std::string html;
  };
  struct TocEntry {
    std::string id, text;
    int level;
  };
  std::string title_;
  std::vector<Block> blocks_;
  std::vector<TocEntry> toc_;
  std::vector<std::string> footer_lines_;
};

}  // namespace hdm::report
