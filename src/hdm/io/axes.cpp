#include "hdm/io/axes.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cctype>
#include <cmath>
#include <numbers>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/core/error.h"
#include "hdm/io/motion_data.h"

namespace hdm {

std::string to_string(UpAxis up) {
  switch (up) {
    case UpAxis::kAuto:
      return "auto";
    case UpAxis::kY:
      return "y";
    case UpAxis::kZ:
      return "z";
  }
  return "?";
}

UpAxis parse_up_axis(std::string_view text, std::string_view where) {
  std::string t(text);
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (t == "auto") return UpAxis::kAuto;
  if (t == "y" || t == "+y") return UpAxis::kY;
  if (t == "z" || t == "+z") return UpAxis::kZ;
  fail("{}: '{}' is not an up axis; use y, z or auto", where, text);
}

Mat3 R_world_from_file(UpAxis up) {
  assert(up != UpAxis::kAuto);
  Mat3 R = Mat3::Identity();
  if (up == UpAxis::kY) {
    R << 1, 0, 0,  //
        0, 0, -1,  //
        0, 1, 0;
  }
  return R;
}

void rotate_markers(MarkerData& markers, const Mat3& R) {
  for (Vec3& p : markers.positions_W) p = R * p;
}

void rotate_force_plate(ForcePlate& plate, const Mat3& R) {
  for (Vec3& c : plate.corners_W) c = R * c;
  plate.centre_W = R * plate.centre_W;
  plate.R_WP = R * plate.R_WP;
  for (Vec3& f : plate.force_W) f = R * f;
  for (Vec3& m : plate.moment_W) m = R * m;
  for (Vec3& c : plate.cop_W) c = R * c;
}

std::optional<UpAxis> guess_up_axis(const MarkerData& m, std::string* reason) {
  auto say = [&](std::string text) {
    if (reason) *reason = std::move(text);
  };
  if (m.markers() < 4) {
    say(fmt::format("too few markers ({}) to tell which axis is up", m.markers()));
    return std::nullopt;
  }
  std::array<std::vector<double>, 3> spreads;
  const int step = std::max(1, m.frames() / 200);  // a few hundred frames are plenty
  for (int f = 0; f < m.frames(); f += step) {
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    int n = 0;
    for (int k = 0; k < m.markers(); ++k) {
      if (!m.valid(f, k)) continue;
      lo = lo.cwiseMin(m.at(f, k));
      hi = hi.cwiseMax(m.at(f, k));
      ++n;
    }
    if (n < 4) continue;
    for (int a = 0; a < 3; ++a) spreads[static_cast<std::size_t>(a)].push_back(hi[a] - lo[a]);
  }
  if (spreads[0].empty()) {
    say("no frame has 4 or more visible markers");
    return std::nullopt;
  }
  std::array<double, 3> median{};
  for (std::size_t a = 0; a < 3; ++a) {
    auto& s = spreads[a];
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
    median[a] = s[s.size() / 2];
  }
  const auto largest = static_cast<std::size_t>(std::max_element(median.begin(), median.end()) - median.begin());
  double second = 0;
  for (std::size_t a = 0; a < 3; ++a)
    if (a != largest) second = std::max(second, median[a]);
  const std::string spread_text = fmt::format("median marker spread x {:.3g}, y {:.3g}, z {:.3g} (m)", median[0], median[1], median[2]);
  if (largest == 0 || !(median[largest] >= 1.5 * second)) {
    say(spread_text + ": no clear vertical axis among y and z");
    return std::nullopt;
  }
  say(spread_text);
  return largest == 1 ? UpAxis::kY : UpAxis::kZ;
}

UpAxis resolve_up_axis(UpAxis requested, std::optional<UpAxis> from_metadata, const MarkerData* markers_F, UpAxis format_default,
                       std::string& reason) {
  if (requested != UpAxis::kAuto) {
    reason = fmt::format("{} (requested with --up)", to_string(requested));
    if (from_metadata && *from_metadata != requested) reason += fmt::format("; the file's metadata says {}", to_string(*from_metadata));
    return requested;
  }
  if (from_metadata) {
    reason = fmt::format("{} (from the file's metadata)", to_string(*from_metadata));
    return *from_metadata;
  }
  if (markers_F) {
    std::string why;
    if (auto guess = guess_up_axis(*markers_F, &why)) {
      reason = fmt::format("{} (guessed from the markers: {}; use --up to override)", to_string(*guess), why);
      return *guess;
    }
    reason = fmt::format("{} (the format's convention; {}; use --up to override)", to_string(format_default), why);
    return format_default;
  }
  reason = fmt::format("{} (the format's convention; use --up to override)", to_string(format_default));
  return format_default;
}

std::optional<UpAxis> up_axis_from_plates(const std::vector<ForcePlate>& plates, std::string* reason) {
  auto say = [&](std::string text) {
    if (reason) *reason = std::move(text);
  };
  if (plates.empty()) {
    say("no force plates");
    return std::nullopt;
  }
  const double cos_tol = std::cos(kPlateNormalTolerance_deg * std::numbers::pi / 180.0);
  std::optional<UpAxis> found;
  for (std::size_t i = 0; i < plates.size(); ++i) {
    const Vec3 n = plates[i].R_WP.col(2);
    std::optional<UpAxis> axis;
    if (n.allFinite() && std::abs(n.y()) >= cos_tol) axis = UpAxis::kY;
    if (n.allFinite() && std::abs(n.z()) >= cos_tol) axis = UpAxis::kZ;
    if (!axis) {
      say(fmt::format("force plate {}'s surface normal ({:.3g}, {:.3g}, {:.3g}) is along neither y nor z", i + 1, n.x(), n.y(), n.z()));
      return std::nullopt;
    }
    if (found && *found != *axis) {
      say(fmt::format("the force plates disagree: plate 1 lies across {}, plate {} across {}", to_string(*found), i + 1, to_string(*axis)));
      return std::nullopt;
    }
    found = axis;
  }
  say(fmt::format("the {} force plate{} lie{} in a {} = const plane", plates.size(), plates.size() == 1 ? "" : "s",
                  plates.size() == 1 ? "s" : "", to_string(*found)));
  return found;
}

UpAxis resolve_up_axis(UpAxis requested, std::optional<UpAxis> from_metadata, const MarkerData* markers_F,
                       const std::vector<ForcePlate>& plates_F, UpAxis format_default, std::string& reason, Diagnostics& diagnostics,
                       const std::string& file) {
  std::string plate_why;
  const std::optional<UpAxis> from_plates = requested == UpAxis::kAuto ? up_axis_from_plates(plates_F, &plate_why) : std::nullopt;
  if (!from_plates) return resolve_up_axis(requested, from_metadata, nullptr, format_default, reason);
  reason = fmt::format("{} (from the force plates: {}; use --up to override)", to_string(*from_plates), plate_why);
  std::optional<UpAxis> from_markers = from_metadata;
  std::string marker_why = "the file's metadata";
  if (!from_markers && markers_F) {
    std::string why;
    from_markers = guess_up_axis(*markers_F, &why);
    marker_why = "the markers (" + why + ")";
  }
  if (from_markers && *from_markers != *from_plates)
    diagnostics.warn("plates.vertical_disagrees",
                     fmt::format("{}: the force plates make {} the vertical ({}) but {} say{} {}; using the plates' {} (check the "
                                 "file, or pass --up to choose)",
                                 file, to_string(*from_plates), plate_why, marker_why, from_metadata ? "s" : "", to_string(*from_markers),
                                 to_string(*from_plates)),
                     -1, file);
  return *from_plates;
}

}  // namespace hdm
