#include "hdm/io/units.h"

#include <array>
#include <cctype>
#include <numbers>

namespace hdm {

namespace {

struct Known {
  std::string_view name;
  UnitKind kind;
  double to_si;
  std::string_view si_name;
};

constexpr std::array<Known, 31> kUnits{{
    {"m", UnitKind::kLength, 1.0, "m"},
    {"meter", UnitKind::kLength, 1.0, "m"},
    {"meters", UnitKind::kLength, 1.0, "m"},
    {"metre", UnitKind::kLength, 1.0, "m"},
    {"metres", UnitKind::kLength, 1.0, "m"},
    {"mm", UnitKind::kLength, 1e-3, "m"},
    {"millimeters", UnitKind::kLength, 1e-3, "m"},
    {"millimetres", UnitKind::kLength, 1e-3, "m"},
    {"cm", UnitKind::kLength, 1e-2, "m"},
    {"in", UnitKind::kLength, 0.0254, "m"},
    {"inch", UnitKind::kLength, 0.0254, "m"},
    {"inches", UnitKind::kLength, 0.0254, "m"},
    {"ft", UnitKind::kLength, 0.3048, "m"},
    {"n", UnitKind::kForce, 1.0, "N"},
    {"kn", UnitKind::kForce, 1e3, "N"},
    {"lbf", UnitKind::kForce, 4.4482216152605, "N"},
    {"nm", UnitKind::kTorque, 1.0, "N.m"},
    {"mn", UnitKind::kTorque, 1.0, "N.m"},
    {"nmm", UnitKind::kTorque, 1e-3, "N.m"},
    {"mmn", UnitKind::kTorque, 1e-3, "N.m"},
    {"ncm", UnitKind::kTorque, 1e-2, "N.m"},
    {"knm", UnitKind::kTorque, 1e3, "N.m"},
    {"deg", UnitKind::kAngle, std::numbers::pi / 180.0, "rad"},
    {"degree", UnitKind::kAngle, std::numbers::pi / 180.0, "rad"},
    {"degrees", UnitKind::kAngle, std::numbers::pi / 180.0, "rad"},
    {"rad", UnitKind::kAngle, 1.0, "rad"},
    {"w", UnitKind::kPower, 1.0, "W"},
    {"v", UnitKind::kVoltage, 1.0, "V"},
    {"mv", UnitKind::kVoltage, 1e-3, "V"},
    {"uv", UnitKind::kVoltage, 1e-6, "V"},
    {"volts", UnitKind::kVoltage, 1.0, "V"},
}};

std::string normalise(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == 0xC2 && i + 1 < text.size()) {
      const auto d = static_cast<unsigned char>(text[i + 1]);
      if (d == 0xB7) {  // middle dot
        ++i;
        continue;
      }
      if (d == 0xB0) {  // degree sign
        out += "deg";
        ++i;
        continue;
      }
      if (d == 0xB5) {  // micro sign
        out += 'u';
        ++i;
        continue;
      }
    }
    if (c == ' ' || c == '.' || c == '*' || c == '-' || c == '\t' || c == 0) continue;
    out += static_cast<char>(std::tolower(c));
  }
  return out;
}

}  // namespace

std::optional<UnitInfo> parse_unit(std::string_view text) {
  std::string t = normalise(text);
  std::string per;
  if (t.size() > 3 && t.ends_with("/kg")) {
    per = "/kg";
    t.resize(t.size() - 3);
  }
  for (const Known& k : kUnits)
    if (t == k.name) return UnitInfo{k.kind, k.to_si, std::string(k.si_name) + per};
  return std::nullopt;
}

std::optional<double> length_to_m(std::string_view text) {
  const auto u = parse_unit(text);
  if (!u || u->kind != UnitKind::kLength || u->si_name != "m") return std::nullopt;
  return u->to_si;
}

}  // namespace hdm
