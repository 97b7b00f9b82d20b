// The C3D writer (c3d.h): a Trial to Intel, DEC or SGI/MIPS bytes with float or integer storage.
// The reader is c3d_read.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/version.h"
#include "hdm/io/c3d.h"
#include "hdm/io/c3d_internal.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/units.h"

namespace hdm {

namespace {

using c3d_internal::kBlock;
using c3d_internal::kDec;
using c3d_internal::kIntel;
using c3d_internal::kMips;

// C3D stores 32-bit floats and 16-bit integers: refuse what does not fit rather than overflow.
float to_f32(double v) {
  if (std::isfinite(v) && std::abs(v) > static_cast<double>(std::numeric_limits<float>::max()))
    fail("C3D writer: the value {} does not fit a 32-bit float", v);
  return static_cast<float>(v);
}

// A 16-bit word; values 32768..65535 are stored as their unsigned bit pattern (counts over 32767).
std::int16_t to_i16(double v) {
  if (!(v >= -32768.0 && v <= 65535.0)) fail("C3D writer: the value {} does not fit a 16-bit C3D integer", v);
  const auto i = static_cast<std::int32_t>(v);
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(i & 0xffff));
}

// Bytes in the target processor's byte order and float format.
class Out {
 public:
  explicit Out(int processor) : processor_(processor) {}
  void u8(std::uint8_t v) { b_.push_back(v); }
  void i8(int v) { b_.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(v))); }
  void u16(std::uint16_t v) {
    if (processor_ == kMips) {
      b_.push_back(static_cast<std::uint8_t>(v >> 8));
      b_.push_back(static_cast<std::uint8_t>(v & 0xff));
    } else {
      b_.push_back(static_cast<std::uint8_t>(v & 0xff));
      b_.push_back(static_cast<std::uint8_t>(v >> 8));
    }
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void f32(float f) {
    const auto u = std::bit_cast<std::uint32_t>(f);
    if (processor_ == kDec) {
      // IEEE 1.f x 2^(E-127) is VAX 0.1f x 2^(e-128) with e = E + 2; zero and denormals become 0.
      const std::uint32_t E = (u >> 23) & 0xffu;
      if (E == 0) {
        for (int k = 0; k < 4; ++k) b_.push_back(0);
        return;
      }
      if (E + 2 > 255) fail("C3D writer: {} is too large for a DEC float", f);
      const std::uint32_t w0 = (u & 0x80000000u ? 0x8000u : 0u) | ((E + 2) << 7) | ((u >> 16) & 0x7fu);
      const std::uint32_t w1 = u & 0xffffu;
      b_.push_back(static_cast<std::uint8_t>(w0 & 0xff));
      b_.push_back(static_cast<std::uint8_t>(w0 >> 8));
      b_.push_back(static_cast<std::uint8_t>(w1 & 0xff));
      b_.push_back(static_cast<std::uint8_t>(w1 >> 8));
      return;
    }
    for (int k = 0; k < 4; ++k) {
      const int shift = processor_ == kMips ? 8 * (3 - k) : 8 * k;
      b_.push_back(static_cast<std::uint8_t>((u >> shift) & 0xff));
    }
  }
  void bytes(std::string_view s) { b_.insert(b_.end(), s.begin(), s.end()); }
  void pad_to_block() { b_.resize((b_.size() + kBlock - 1) / kBlock * kBlock, 0); }
  void append(const Out& other) { b_.insert(b_.end(), other.b_.begin(), other.b_.end()); }
  [[nodiscard]] std::size_t size() const { return b_.size(); }
  std::vector<std::uint8_t>& data() { return b_; }
  void put_u16_at(std::size_t o, std::uint16_t v) {
    if (processor_ == kMips) {
      b_[o] = static_cast<std::uint8_t>(v >> 8);
      b_[o + 1] = static_cast<std::uint8_t>(v & 0xff);
    } else {
      b_[o] = static_cast<std::uint8_t>(v & 0xff);
      b_[o + 1] = static_cast<std::uint8_t>(v >> 8);
    }
  }

 private:
  int processor_;
  std::vector<std::uint8_t> b_;
};

// A parameter to write: typed values, encoded for the target processor at the end.
struct OutParam {
  std::string name;
  int type = 2;
  std::vector<int> dims;
  std::vector<double> numbers;
  std::string chars;  // char data, dims[0] x count, already padded
  std::string description;
  bool locked = false;  // written with a negative name length
};

struct OutGroup {
  std::string name, description;
  std::vector<OutParam> params;

  void ints(const std::string& n, const std::vector<int>& values, const std::vector<int>& dims = {}, const std::string& desc = {}) {
    params.push_back({n,
                      2,
                      dims.empty() ? std::vector<int>{static_cast<int>(values.size())} : dims,
                      std::vector<double>(values.begin(), values.end()),
                      {},
                      desc});
  }
  void int_scalar(const std::string& n, int value, const std::string& desc = {}) {
    params.push_back({n, 2, {}, {double(value)}, {}, desc});
  }
  void floats(const std::string& n, const std::vector<float>& values, const std::vector<int>& dims = {}, const std::string& desc = {}) {
    params.push_back({n,
                      4,
                      dims.empty() ? std::vector<int>{static_cast<int>(values.size())} : dims,
                      std::vector<double>(values.begin(), values.end()),
                      {},
                      desc});
  }
  void float_scalar(const std::string& n, float value, const std::string& desc = {}) {
    params.push_back({n, 4, {}, {double(value)}, {}, desc});
  }
  void string(const std::string& n, const std::string& value, const std::string& desc = {}) {
    params.push_back({n, -1, {static_cast<int>(value.size())}, {}, value, desc});
  }
  // A list split into n, n2, n3, ... of at most 255 entries each (C3D dimensions are bytes).
  template <typename Make>
  void chunked(const std::string& n, std::size_t count, Make make) {
    std::size_t start = 0;
    for (int k = 1;; ++k) {
      const std::size_t c = std::min<std::size_t>(255, count - start);
      make(k == 1 ? n : fmt::format("{}{}", n, k), start, c);
      start += c;
      if (start >= count) break;
    }
  }
  void strings(const std::string& n, const std::vector<std::string>& values, const std::string& desc = {}) {
    std::size_t width = 1;
    for (const auto& s : values) width = std::max(width, s.size());
    if (width > 255) fail("C3D writer: a string in {}:{} ('{}...') is longer than 255 characters", name, n, values[0].substr(0, 20));
    chunked(n, values.size(), [&](const std::string& pn, std::size_t start, std::size_t count) {
      OutParam p{pn, -1, {static_cast<int>(width), static_cast<int>(count)}, {}, {}, desc};
      for (std::size_t i = 0; i < count; ++i) {
        std::string s = values[start + i];
        s.resize(width, ' ');
        p.chars += s;
      }
      params.push_back(std::move(p));
    });
  }
  void number_list(const std::string& n, int type, const std::vector<double>& values, const std::string& desc = {}) {
    chunked(n, values.size(), [&](const std::string& pn, std::size_t start, std::size_t count) {
      params.push_back({pn,
                        type,
                        {static_cast<int>(count)},
                        std::vector<double>(values.begin() + static_cast<std::ptrdiff_t>(start),
                                            values.begin() + static_cast<std::ptrdiff_t>(start + count)),
                        {},
                        desc});
    });
  }
};

void encode_parameters(Out& out, const std::vector<OutGroup>& groups) {
  std::size_t pending_next = 0;  // position of the previous record's "next" word, 0 if none
  auto start_record = [&]() {
    if (pending_next != 0) out.put_u16_at(pending_next, static_cast<std::uint16_t>(out.size() - pending_next));
  };
  if (groups.size() > 127) fail("C3D writer: {} parameter groups; C3D holds at most 127", groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].name.empty() || groups[g].name.size() > 127)
      fail("C3D writer: the group name '{}' is empty or longer than 127 characters", groups[g].name.substr(0, 20));
    start_record();
    out.i8(static_cast<int>(groups[g].name.size()));
    out.i8(-(static_cast<int>(g) + 1));
    out.bytes(groups[g].name);
    pending_next = out.size();
    out.u16(0);
    const std::string desc = groups[g].description.substr(0, 255);
    out.u8(static_cast<std::uint8_t>(desc.size()));
    out.bytes(desc);
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (const OutParam& p : groups[g].params) {
      for (int d : p.dims)
        if (d > 255 || d < 0) fail("C3D writer: {}:{} has a dimension of {}; C3D dimensions are at most 255", groups[g].name, p.name, d);
      if (p.name.empty() || p.name.size() > 127)
        fail("C3D writer: the parameter name '{}' in group {} is empty or longer than 127 characters", p.name.substr(0, 20),
             groups[g].name);
      start_record();
      out.i8(p.locked ? -static_cast<int>(p.name.size()) : static_cast<int>(p.name.size()));
      out.i8(static_cast<int>(g) + 1);
      out.bytes(p.name);
      pending_next = out.size();
      out.u16(0);
      out.i8(p.type);
      out.u8(static_cast<std::uint8_t>(p.dims.size()));
      for (int d : p.dims) out.u8(static_cast<std::uint8_t>(d));
      if (p.type == -1) out.bytes(p.chars);
      for (double v : p.numbers) {
        if (p.type == 2)
          out.i16(to_i16(v));
        else if (p.type == 1)
          out.u8(static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)));
        else
          out.f32(to_f32(v));
      }
      const std::string desc = p.description.substr(0, 255);
      out.u8(static_cast<std::uint8_t>(desc.size()));
      out.bytes(desc);
    }
  }
  // The last record's "next" stays 0; a zero name length follows as an end marker.
  out.u8(0);
  out.u8(0);
}

// A 32-bit frame number as the two signed 16-bit words of TRIAL:ACTUAL_START_FIELD/END_FIELD.
std::vector<int> split_field(std::int64_t v) {
  return {static_cast<int>(static_cast<std::int16_t>(static_cast<std::uint16_t>(v & 0xffff))),
          static_cast<int>(static_cast<std::int16_t>(static_cast<std::uint16_t>((v >> 16) & 0xffff)))};
}

bool reusable_type2(const ForcePlate& fp, const AnalogData& a) {
  if (fp.type != 2 || fp.channels.size() != 6) return false;
  for (std::size_t k = 0; k < 6; ++k) {
    const int c = fp.channels[k];
    if (c < 0 || c >= a.channels() || static_cast<std::size_t>(c) >= a.units.size()) return false;
    const auto u = parse_unit(a.units[static_cast<std::size_t>(c)]);
    const UnitKind want = k < 3 ? UnitKind::kForce : UnitKind::kTorque;
    if (!u || u->kind != want || u->to_si != 1.0 || u->si_name.ends_with("/kg")) return false;
  }
  return true;
}

// The string, or a blank for an empty one (C3D strings are never empty).
std::string nonempty(const std::string& s) {
  return s.empty() ? std::string(" ") : s;
}

// Largest |value| of a finite set, 0 if none.
double max_abs(const Eigen::Ref<const Eigen::VectorXd>& v) {
  double m = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::isfinite(v[i])) m = std::max(m, std::abs(v[i]));
  return m;
}

// A force plate as written: type 2 on six analog channels (0-based), the sensor at origin_P.
struct PlateOut {
  const ForcePlate* fp;
  std::vector<int> channels;
  Vec3 origin_P;
};

// The analog channels to write: the trial's own, then six new ones per force plate that cannot
// reuse its channels.
struct AnalogOut {
  std::vector<std::string> labels, units, descriptions;  // every channel
  std::vector<Eigen::MatrixXd> plate_blocks;             // the new channels, samples x 6 per plate
  std::vector<PlateOut> plates;
  std::int64_t samples = -1;  // -1 with neither analog channels nor force plates
  double rate_hz = 0;

  [[nodiscard]] int channels() const { return static_cast<int>(labels.size()); }
};

// How many frames, at what rate, and how many points, channels and samples per frame to write.
struct FrameLayout {
  int frames = 0;
  double rate_hz = 0;                // frame rate
  int points = 0;                    // markers, then derived points
  int channels = 0;                  // analog channels
  int per_frame = 0;                 // analog samples per frame
  std::int64_t first = 1, last = 1;  // frame numbers (TRIAL:ACTUAL_START_FIELD/END_FIELD)
};

// POINT:SCALE and ANALOG:SCALE for the chosen storage.
struct Scales {
  bool integer = false;        // 16-bit integer storage
  float point = 0;             // mm per residual step (float) or per coordinate step (integer)
  float header = 0;            // POINT:SCALE and the header's scale: negative for float storage
  std::vector<double> analog;  // per channel; 1 for float storage
};

// What the writer decides before it encodes anything.
struct WritePlan {
  FrameLayout layout;
  AnalogOut analog;
  Scales scales;
};

// The frames of markers and derived points, which must agree (0 without either).
int point_frames(const Trial& trial) {
  const MarkerData& m = trial.markers;
  const DerivedPoints& d = trial.derived_points;
  if (m.positions_W.size() != static_cast<std::size_t>(m.frames()) * static_cast<std::size_t>(m.markers()))
    fail("C3D writer: {} positions do not fill {} markers", m.positions_W.size(), m.markers());
  int frames = m.markers() > 0 ? m.frames() : 0;
  if (d.points() > 0) {
    if (d.values.size() % static_cast<std::size_t>(d.points()) != 0 || d.kinds.size() != d.labels.size())
      fail("C3D writer: the derived points' values, kinds and labels do not match");
    const int dframes = static_cast<int>(d.values.size() / static_cast<std::size_t>(d.points()));
    if (m.markers() > 0 && dframes != frames) fail("C3D writer: {} frames of derived points but {} of markers", dframes, frames);
    frames = dframes;
  }
  return frames;
}

// New type-2 channels for plate i (1-based in their names), computed from its wrench with the sensor
// at the surface centre (ORIGIN 0).
void add_plate_channels(const ForcePlate& fp, std::size_t i, AnalogOut& out) {
  ForcePlate g = fp;
  g.type = 2;
  g.origin_P = Vec3::Zero();
  set_plate_geometry(g);
  std::vector<Vec3> F, M;
  plate_frame_wrench(g, F, M);
  Eigen::MatrixXd block(static_cast<Eigen::Index>(F.size()), 6);
  for (std::size_t s = 0; s < F.size(); ++s) {
    block.row(static_cast<Eigen::Index>(s)).head<3>() = F[s].transpose();
    block.row(static_cast<Eigen::Index>(s)).tail<3>() = M[s].transpose();
  }
  out.plate_blocks.push_back(std::move(block));
  std::vector<int> ch;
  static constexpr std::array<const char*, 6> kNames{"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
  for (std::size_t k = 0; k < 6; ++k) {
    ch.push_back(out.channels());
    out.labels.push_back(fmt::format("{}{}", kNames[k], i + 1));
    out.units.emplace_back(k < 3 ? "N" : "N.m");
    out.descriptions.push_back(fmt::format("force plate {} (hdm)", i + 1));
  }
  out.plates.push_back({&fp, ch, Vec3::Zero()});
}

// Analog channels: the trial's own, then 6 new ones per force plate that cannot reuse its channels.
AnalogOut analog_out(const Trial& trial) {
  const AnalogData& a = trial.analog;
  if (static_cast<std::size_t>(a.channels()) > a.labels.size() && a.channels() > 0)
    fail("C3D writer: {} analog channels but {} labels", a.channels(), a.labels.size());
  AnalogOut out;
  out.labels = a.labels;
  out.units = a.units;
  out.descriptions = a.descriptions;
  out.labels.resize(static_cast<std::size_t>(a.channels()));
  out.units.resize(out.labels.size());
  out.descriptions.resize(out.labels.size());
  out.samples = a.channels() > 0 ? a.samples() : -1;
  out.rate_hz = a.channels() > 0 ? a.rate_hz : 0.0;
  for (std::size_t i = 0; i < trial.force_plates.size(); ++i) {
    const ForcePlate& fp = trial.force_plates[i];
    if (fp.type == 0 || !std::all_of(fp.corners_W.begin(), fp.corners_W.end(), [](const Vec3& c) { return c.allFinite(); }))
      fail("C3D writer: force plate {} has no corners (it was read from a GRF table); C3D needs the plate's geometry; write a .mot instead",
           i + 1);
    if (fp.moment_W.size() != fp.force_W.size())
      fail("C3D writer: force plate {} has {} forces but {} moments", i + 1, fp.force_W.size(), fp.moment_W.size());
    if (out.samples >= 0 && fp.samples() != out.samples)
      fail("C3D writer: force plate {} has {} samples but the analog data have {}; they must match", i + 1, fp.samples(), out.samples);
    out.samples = fp.samples();
    if (out.rate_hz == 0.0) out.rate_hz = fp.rate_hz;
    if (reusable_type2(fp, a))
      out.plates.push_back({&fp, fp.channels, fp.origin_P});
    else
      add_plate_channels(fp, i, out);
  }
  return out;
}

// The frame rate (the analog rate when the trial has no marker rate) and the analog samples per
// frame, which must be whole; the counts C3D can hold.
FrameLayout frame_layout(const Trial& trial, int frames, const AnalogOut& analog) {
  const MarkerData& m = trial.markers;
  const DerivedPoints& d = trial.derived_points;
  FrameLayout L;
  L.frames = frames;
  L.rate_hz = m.rate_hz;
  L.channels = analog.channels();
  std::int64_t nsamples = analog.samples;
  if (L.channels > 0 && nsamples < 0) nsamples = 0;
  if (L.channels > 0) {
    const double arate = analog.rate_hz;
    if (!(arate > 0)) fail("C3D writer: the analog rate is {} Hz; it must be positive", arate);
    if (!(L.rate_hz > 0)) L.rate_hz = arate;
    const double ratio = arate / L.rate_hz;
    L.per_frame = static_cast<int>(std::lround(ratio));
    if (L.per_frame < 1 || std::abs(ratio - L.per_frame) > 1e-9 * ratio)
      fail("C3D writer: the analog rate {} Hz is not a whole multiple of the marker rate {} Hz; resample first", arate, L.rate_hz);
    if (L.frames == 0 && m.markers() == 0 && d.points() == 0) L.frames = static_cast<int>(nsamples / L.per_frame);
    if (nsamples != static_cast<std::int64_t>(L.frames) * L.per_frame)
      fail("C3D writer: {} analog samples do not fill {} frames at {} samples per frame", nsamples, L.frames, L.per_frame);
  }
  if (!(L.rate_hz > 0) || !std::isfinite(L.rate_hz)) fail("C3D writer: the marker rate is {} Hz; it must be positive", L.rate_hz);
  L.points = m.markers() + d.points();
  if (L.points > 65535) fail("C3D writer: {} points; C3D holds at most 65535", L.points);
  if (static_cast<std::int64_t>(L.channels) * L.per_frame > 65535)
    fail("C3D writer: {} channels x {} samples per frame exceed the 65535 analog values a C3D frame can hold", L.channels, L.per_frame);
  L.first = std::max<std::int64_t>(1, m.first_frame);
  L.last = L.first + std::max(L.frames, 1) - 1;
  return L;
}

// POINT:SCALE. Float storage: |scale| is the residual step (mm), at least 0.01 mm and large enough
// for the largest residual in 255 steps. Integer storage: the coordinate step (mm), so that the
// largest coordinate fits in 16 bits; ANALOG:SCALE likewise per channel.
Scales storage_scales(const Trial& trial, const AnalogOut& analog, bool integer) {
  const MarkerData& m = trial.markers;
  const AnalogData& a = trial.analog;
  Scales s;
  s.integer = integer;
  double max_res_mm = 0;
  for (double r : m.residuals)
    if (std::isfinite(r)) max_res_mm = std::max(max_res_mm, r * 1000.0);
  s.point = to_f32(std::max(0.01, max_res_mm / 255.0));
  if (integer) {
    double max_mm = 0;
    for (const Vec3& p : m.positions_W)
      if (p.allFinite()) max_mm = std::max(max_mm, p.cwiseAbs().maxCoeff() * 1000.0);
    for (const Vec3& p : trial.derived_points.values)
      if (p.allFinite()) max_mm = std::max(max_mm, p.cwiseAbs().maxCoeff());
    s.point = to_f32(std::max(1e-4, max_mm / 32000.0));
  }
  s.header = integer ? s.point : -s.point;
  s.analog.assign(static_cast<std::size_t>(analog.channels()), 1.0);
  if (integer) {
    for (int c = 0; c < a.channels(); ++c) s.analog[static_cast<std::size_t>(c)] = std::max(1e-12, max_abs(a.values.col(c)) / 32000.0);
    for (std::size_t b = 0; b < analog.plate_blocks.size(); ++b)
      for (int c = 0; c < 6; ++c)
        s.analog[static_cast<std::size_t>(a.channels()) + 6 * b + static_cast<std::size_t>(c)] =
            std::max(1e-12, max_abs(analog.plate_blocks[b].col(c)) / 32000.0);
    for (double& v : s.analog) v = to_f32(v);
  }
  return s;
}

WritePlan plan_c3d(const Trial& trial, bool integer) {
  const int frames = point_frames(trial);
  WritePlan plan;
  plan.analog = analog_out(trial);
  plan.layout = frame_layout(trial, frames, plan.analog);
  plan.scales = storage_scales(trial, plan.analog, integer);
  return plan;
}

// ---------------------------------------------------------------------------------------------------
// Parameter groups

// POINT:ANGLES, FORCES, ... list the derived points of each kind, with the kind's unit.
void add_derived_kinds(OutGroup& g, const DerivedPoints& d, const std::string& prefix) {
  struct KindOut {
    const char* kind;
    const char* list;
    const char* unit_key;
  };
  for (const KindOut k : {KindOut{"angle", "ANGLES", "ANGLE_UNITS"}, KindOut{"force", "FORCES", "FORCE_UNITS"},
                          KindOut{"moment", "MOMENTS", "MOMENT_UNITS"}, KindOut{"power", "POWERS", "POWER_UNITS"},
                          KindOut{"scalar", "SCALARS", "SCALAR_UNITS"}, KindOut{"reaction", "REACTIONS", "REACTION_UNITS"}}) {
    std::vector<std::string> list;
    std::string unit;
    for (int i = 0; i < d.points(); ++i) {
      const auto is = static_cast<std::size_t>(i);
      if (d.kinds[is] != k.kind) continue;
      list.push_back(prefix + d.labels[is]);
      if (unit.empty() && is < d.units.size()) unit = d.units[is];
    }
    if (list.empty()) continue;
    g.strings(k.list, list);
    g.string(k.unit_key, nonempty(unit));
  }
}

OutGroup point_group(const Trial& trial, const FrameLayout& L, const Scales& s) {
  const MarkerData& m = trial.markers;
  const DerivedPoints& d = trial.derived_points;
  const std::string& pre = m.subject_prefix;
  OutGroup g{"POINT", "3-D point parameters", {}};
  g.int_scalar("USED", L.points > 32767 ? L.points - 65536 : L.points, "number of points");
  g.float_scalar("SCALE", s.header, s.integer ? "coordinate step (mm)" : "negative: float storage; |scale| is the residual step (mm)");
  g.float_scalar("RATE", to_f32(L.rate_hz), "frame rate (Hz)");
  g.int_scalar("DATA_START", 0);  // set by encode_parameter_section, once the section's size is known
  g.int_scalar("FRAMES", L.frames > 32767 ? (L.frames > 65535 ? -1 : L.frames - 65536) : L.frames, "number of frames (unsigned)");
  g.string("UNITS", "mm", "point units");
  std::vector<std::string> labels;
  for (const auto& l : m.labels) labels.push_back(pre + l);
  for (const auto& l : d.labels) labels.push_back(pre + l);
  if (!labels.empty()) {
    g.strings("LABELS", labels);
    g.strings("DESCRIPTIONS", std::vector<std::string>(labels.size(), " "));
  }
  g.string("X_SCREEN", "+X");
  g.string("Y_SCREEN", "+Z");
  add_derived_kinds(g, d, pre);
  return g;
}

OutGroup analog_group(const AnalogOut& analog, const Scales& s) {
  const int channels = analog.channels();
  OutGroup g{"ANALOG", "analog data parameters", {}};
  g.int_scalar("USED", channels, "number of analog channels");
  g.float_scalar("RATE", to_f32(channels > 0 ? analog.rate_hz : 0.0), "analog sample rate (Hz)");
  g.float_scalar("GEN_SCALE", 1.0f);
  if (channels > 0) {
    g.number_list("SCALE", 4, s.analog);
    g.number_list("OFFSET", 2, std::vector<double>(static_cast<std::size_t>(channels), 0.0));
    g.strings("LABELS", analog.labels);
    std::vector<std::string> desc, units;
    for (const auto& x : analog.descriptions) desc.push_back(nonempty(x));
    for (const auto& u : analog.units) units.push_back(nonempty(u));
    g.strings("DESCRIPTIONS", desc);
    g.strings("UNITS", units);
  }
  g.string("FORMAT", "SIGNED");
  return g;
}

OutGroup force_platform_group(const std::vector<PlateOut>& plates) {
  OutGroup g{"FORCE_PLATFORM", "force platform parameters", {}};
  g.int_scalar("USED", static_cast<int>(plates.size()));
  if (plates.empty()) return g;
  if (plates.size() > 255) fail("C3D writer: {} force plates; C3D holds at most 255", plates.size());
  std::vector<int> types, chan;
  std::vector<float> corners, origin;
  for (const PlateOut& p : plates) {
    types.push_back(2);
    for (const Vec3& c : p.fp->corners_W)
      for (int k = 0; k < 3; ++k) corners.push_back(to_f32(c[k] * 1000.0));
    for (int k = 0; k < 3; ++k) origin.push_back(to_f32(p.origin_P[k] * 1000.0));
    for (int c : p.channels) chan.push_back(c + 1);
  }
  const int n = static_cast<int>(plates.size());
  g.ints("TYPE", types, {n});
  g.ints("ZERO", {0, 0}, {2});
  g.floats("CORNERS", corners, {3, 4, n}, "mm, lab frame");
  g.floats("ORIGIN", origin, {3, n}, "mm, plate frame");
  g.ints("CHANNEL", chan, {6, n});
  return g;
}

// EVENT, with times as (minutes, seconds) of capture time; the trial's first frame is at start_time_s.
OutGroup event_group(const std::vector<Event>& events, double start_time_s) {
  if (events.size() > 255) fail("C3D writer: {} events; the EVENT group holds at most 255", events.size());
  OutGroup g{"EVENT", "events", {}};
  const int n = static_cast<int>(events.size());
  std::vector<std::string> labels, contexts, descriptions, subjects;
  std::vector<float> times;
  std::vector<int> icons, flags;
  for (const Event& e : events) {
    labels.push_back(nonempty(e.label));
    contexts.push_back(nonempty(e.context));
    descriptions.push_back(nonempty(e.description));
    subjects.push_back(nonempty(e.subject));
    const double tf = e.time_s + start_time_s;
    const double minutes = std::floor(tf / 60.0);
    times.push_back(to_f32(minutes));
    times.push_back(to_f32(tf - 60.0 * minutes));
    icons.push_back(e.icon_id);
    flags.push_back(0);
  }
  g.int_scalar("USED", n);
  g.strings("CONTEXTS", contexts);
  g.strings("LABELS", labels);
  g.strings("DESCRIPTIONS", descriptions);
  g.strings("SUBJECTS", subjects);
  g.floats("TIMES", times, {2, n}, "minutes, seconds of capture time");
  g.ints("ICON_IDS", icons, {n});
  g.ints("GENERIC_FLAGS", flags, {n});
  return g;
}

OutGroup trial_group(const FrameLayout& L) {
  if (L.last > 0xffffffffLL) fail("C3D writer: frame number {} is beyond what TRIAL:ACTUAL_END_FIELD can hold (2^32 - 1)", L.last);
  OutGroup g{"TRIAL", "trial parameters", {}};
  g.ints("ACTUAL_START_FIELD", split_field(L.first), {2});
  g.ints("ACTUAL_END_FIELD", split_field(L.last), {2});
  g.float_scalar("CAMERA_RATE", to_f32(L.rate_hz));
  return g;
}

OutGroup subjects_group(const std::string& prefix) {
  OutGroup g{"SUBJECTS", "subjects", {}};
  g.int_scalar("USED", 1);
  g.int_scalar("USES_PREFIXES", 1);
  g.strings("NAMES", {prefix.ends_with(':') ? prefix.substr(0, prefix.size() - 1) : prefix});
  g.strings("LABEL_PREFIXES", {prefix});
  return g;
}

OutGroup manufacturer_group() {
  OutGroup g{"MANUFACTURER", "the program that wrote this file", {}};
  g.string("COMPANY", "hdm");
  g.string("SOFTWARE", "hdm");
  g.string("VERSION_LABEL", kVersion);
  return g;
}

// The groups the writer makes from the trial alone; a file's own copies of them are never kept.
constexpr std::array<std::string_view, 5> kOwnedGroups{"POINT", "ANALOG", "FORCE_PLATFORM", "TRIAL", "EVENT"};

// A parameter as the file stored it, to be written again unchanged.
OutParam kept_parameter(const C3dGroup& g, const C3dParameter& p) {
  std::size_t count = 1;
  for (int d : p.dims) {
    if (d < 0 || d > 255) fail("C3D writer: the kept parameter {}:{} has a dimension of {}; C3D dimensions are 0 to 255", g.name, p.name, d);
    count *= static_cast<std::size_t>(d);
  }
  OutParam o{p.name, p.type, p.dims, {}, {}, p.description, p.locked};
  if (p.type == -1) {
    const std::size_t width = p.dims.empty() ? 1 : static_cast<std::size_t>(p.dims[0]);
    for (const std::string& str : p.strings) {
      std::string padded = str.substr(0, width);
      padded.resize(width, ' ');
      o.chars += padded;
    }
    o.chars.resize(count, ' ');
  } else if (p.type == 1 || p.type == 2 || p.type == 4) {
    if (p.numbers.size() != count)
      fail("C3D writer: the kept parameter {}:{} has {} values for its {} elements", g.name, p.name, p.numbers.size(), count);
    o.numbers = p.numbers;
  } else {
    fail("C3D writer: the kept parameter {}:{} has type {}, not -1, 1, 2 or 4", g.name, p.name, p.type);
  }
  return o;
}

// The trial's C3D groups the writer does not own: copied whole, or, for a group the writer also
// writes (SUBJECTS, MANUFACTURER), the parameters it does not set are added to it.
void add_kept_groups(const Trial& trial, std::vector<OutGroup>& groups) {
  for (const C3dGroup& g : trial.c3d_groups) {
    if (g.name.empty() || std::find(kOwnedGroups.begin(), kOwnedGroups.end(), g.name) != kOwnedGroups.end()) continue;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const OutGroup& o) { return o.name == g.name; });
    if (it == groups.end()) {
      groups.push_back({g.name, g.description, {}});
      it = groups.end() - 1;
    }
    // Only the writer's own parameters replace the file's: a file's repeated records (Vicon's
    // PROCESSING has some) are all kept, in order.
    const std::size_t own = it->params.size();
    for (const C3dParameter& p : g.parameters) {
      if (p.name.empty()) continue;
      const auto own_end = it->params.begin() + static_cast<std::ptrdiff_t>(own);
      const bool written = std::any_of(it->params.begin(), own_end, [&](const OutParam& o) { return o.name == p.name; });
      if (!written) it->params.push_back(kept_parameter(g, p));
    }
  }
}

// Every group, POINT first (encode_parameter_section sets its DATA_START), then the kept ones.
std::vector<OutGroup> parameter_groups(const Trial& trial, const WritePlan& plan) {
  std::vector<OutGroup> groups;
  groups.push_back(point_group(trial, plan.layout, plan.scales));
  groups.push_back(analog_group(plan.analog, plan.scales));
  groups.push_back(force_platform_group(plan.analog.plates));
  if (!trial.events.empty()) groups.push_back(event_group(trial.events, trial.markers.start_time_s()));
  groups.push_back(trial_group(plan.layout));
  if (!trial.markers.subject_prefix.empty()) groups.push_back(subjects_group(trial.markers.subject_prefix));
  groups.push_back(manufacturer_group());
  add_kept_groups(trial, groups);
  return groups;
}

// ---------------------------------------------------------------------------------------------------
// Encoding

// The parameter section and the block the data section starts in.
struct EncodedParameters {
  Out bytes;
  std::size_t data_block = 0;
};

// Parameter section (block 2 onwards), encoded twice: the second time with POINT:DATA_START known.
EncodedParameters encode_parameter_section(std::vector<OutGroup>& groups, int proc) {
  auto encode = [&groups, proc]() {
    Out params(proc);
    params.u8(1);
    params.u8(0x50);
    params.u8(0);
    params.u8(static_cast<std::uint8_t>(proc));
    encode_parameters(params, groups);
    params.pad_to_block();
    return params;
  };
  const std::size_t param_blocks = encode().size() / kBlock;
  if (param_blocks > 255) fail("C3D writer: the parameters need {} blocks; C3D allows 255 (too many labels?)", param_blocks);
  const std::size_t data_block = 2 + param_blocks;
  for (OutParam& p : groups[0].params)
    if (p.name == "DATA_START") p.numbers = {static_cast<double>(data_block)};
  Out params = encode();
  params.data()[2] = static_cast<std::uint8_t>(param_blocks);
  return {std::move(params), data_block};
}

// The header (block 1).
void put_header(Out& out, const WritePlan& plan, std::size_t data_block) {
  const FrameLayout& L = plan.layout;
  out.u8(2);
  out.u8(0x50);
  out.u16(static_cast<std::uint16_t>(L.points));
  out.u16(static_cast<std::uint16_t>(L.channels * L.per_frame));
  out.u16(static_cast<std::uint16_t>(std::min<std::int64_t>(L.first, 65535)));
  out.u16(static_cast<std::uint16_t>(std::min<std::int64_t>(L.last, 65535)));
  out.u16(10);
  out.f32(plan.scales.header);
  out.u16(static_cast<std::uint16_t>(data_block));
  out.u16(static_cast<std::uint16_t>(L.per_frame));
  out.f32(to_f32(L.rate_hz));
  out.pad_to_block();
}

// One point: x, y, z in mm and the residual word (-1 for a missing point).
void put_point(Out& out, const Scales& s, const Vec3& p_file, double residual_mm) {
  const bool integer = s.integer;
  const double step = s.point;
  if (!p_file.allFinite()) {
    for (int c = 0; c < 3; ++c) integer ? out.i16(0) : out.f32(0.0f);
    integer ? out.i16(-1) : out.f32(-1.0f);
    return;
  }
  if (integer) {
    for (int c = 0; c < 3; ++c) out.i16(static_cast<std::int16_t>(std::clamp(std::round(p_file[c] / step), -32767.0, 32767.0)));
  } else {
    for (int c = 0; c < 3; ++c) out.f32(to_f32(p_file[c]));
  }
  const double steps = std::isfinite(residual_mm) ? std::clamp(std::round(residual_mm / step), 0.0, 255.0) : 0.0;
  integer ? out.i16(static_cast<std::int16_t>(steps)) : out.f32(static_cast<float>(steps));
}

// One sample of analog channel c.
void put_analog(Out& out, const Scales& s, double v, std::size_t c) {
  if (s.integer)
    out.i16(std::isfinite(v) ? static_cast<std::int16_t>(std::clamp(std::round(v / s.analog[c]), -32768.0, 32767.0)) : 0);
  else
    out.f32(to_f32(v));
}

// The data section: per frame the markers, the derived points, then the analog samples.
void put_frames(Out& out, const Trial& trial, const WritePlan& plan) {
  const MarkerData& m = trial.markers;
  const DerivedPoints& d = trial.derived_points;
  const AnalogData& a = trial.analog;
  const Scales& s = plan.scales;
  const std::vector<Eigen::MatrixXd>& blocks = plan.analog.plate_blocks;
  const int nm = m.markers();
  const int na = a.channels();
  const int per_frame = plan.layout.per_frame;
  for (int f = 0; f < plan.layout.frames; ++f) {
    for (int k = 0; k < nm; ++k) put_point(out, s, m.at(f, k) * 1000.0, m.residual(f, k) * 1000.0);
    for (int k = 0; k < d.points(); ++k)
      put_point(out, s, d.values[static_cast<std::size_t>(f) * static_cast<std::size_t>(d.points()) + static_cast<std::size_t>(k)], 0.0);
    for (int j = 0; j < per_frame; ++j) {
      const Eigen::Index row = static_cast<Eigen::Index>(f) * per_frame + j;
      for (int c = 0; c < na; ++c) put_analog(out, s, a.values(row, c), static_cast<std::size_t>(c));
      for (std::size_t b = 0; b < blocks.size(); ++b)
        for (int c = 0; c < 6; ++c)
          put_analog(out, s, blocks[b](row, c), static_cast<std::size_t>(na) + 6 * b + static_cast<std::size_t>(c));
    }
  }
}

}  // namespace

std::vector<std::uint8_t> c3d_bytes(const Trial& trial, const C3dWriteOptions& options) {
  const int proc = options.processor;
  if (proc != kIntel && proc != kDec && proc != kMips) fail("C3D writer: processor {} is not 84 (Intel), 85 (DEC) or 86 (SGI/MIPS)", proc);
  const WritePlan plan = plan_c3d(trial, options.integer);
  std::vector<OutGroup> groups = parameter_groups(trial, plan);
  const EncodedParameters params = encode_parameter_section(groups, proc);

  Out out(proc);
  put_header(out, plan, params.data_block);
  out.append(params.bytes);
  put_frames(out, trial, plan);
  out.pad_to_block();
  return std::move(out.data());
}

void write_c3d(const std::string& path, const Trial& trial, const C3dWriteOptions& options) {
  const std::vector<std::uint8_t> b = c3d_bytes(trial, options);
  write_text_file(path, std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
}

}  // namespace hdm
