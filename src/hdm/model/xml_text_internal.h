#pragma once
// Numbers, vectors and attribute values as the model exporters write them into XML (mjcf_export,
// urdf_export): 17 significant digits, so that a double reads back to the same bits.
#include <fmt/format.h>

#include <string>

#include "hdm/core/rotation.h"

namespace hdm::xml_text {

inline std::string number(double v) {
  return fmt::format("{:.17g}", v);
}
inline std::string vec(const Vec3& v) {
  return fmt::format("{} {} {}", number(v.x()), number(v.y()), number(v.z()));
}

// & < > " become entities, for a quoted attribute value.
inline std::string attribute(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

}  // namespace hdm::xml_text
