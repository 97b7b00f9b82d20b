#pragma once
// Unit strings as motion files spell them ("mm", "Nmm", "N.m", "deg", "mV", "Nmm/kg") and their factor
// to SI. Used at every reader boundary so that nothing past the readers sees a non-SI unit.
#include <optional>
#include <string>
#include <string_view>

namespace hdm {

enum class UnitKind { kLength, kForce, kTorque, kAngle, kPower, kVoltage };

struct UnitInfo {
  UnitKind kind = UnitKind::kLength;
  double to_si = 1.0;   // multiply a value in this unit by to_si to get SI
  std::string si_name;  // "m", "N", "N.m", "rad", "W", "V", with "/kg" kept for per-kilogram units
};

// Case-insensitive; ignores spaces, '.', '*', '-' and the middle dot, so "N.mm", "Nmm" and "N mm" are
// the same. "Nm" is newton metre (motion files never mean nanometre). nullopt for anything unknown.
std::optional<UnitInfo> parse_unit(std::string_view text);

// The factor from a length unit to metres, or nullopt when `text` is not a known length unit.
std::optional<double> length_to_m(std::string_view text);

}  // namespace hdm
