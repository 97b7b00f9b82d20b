// The C3D reader (c3d.h): header, parameter section and data section to a Trial. The writer is
// c3d_write.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/axes.h"
#include "hdm/io/c3d.h"
#include "hdm/io/c3d_internal.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/text_fields.h"
#include "hdm/io/units.h"

namespace hdm {

namespace {

using c3d_internal::kBlock;
using c3d_internal::kDec;
using c3d_internal::kIntel;
using c3d_internal::kMips;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* processor_name(int p) {
  switch (p) {
    case kIntel:
      return "Intel";
    case kDec:
      return "DEC";
    case kMips:
      return "SGI/MIPS";
  }
  return "unknown";
}

// Bounds-checked access to the file's bytes in its processor's byte order and float format.
class ByteView {
 public:
  ByteView(std::span<const std::uint8_t> bytes, const std::string& name) : b_(bytes), name_(name) {}
  void set_processor(int p) { processor_ = p; }
  [[nodiscard]] std::uint64_t size() const { return b_.size(); }
  [[nodiscard]] const std::string& name() const { return name_; }

  void need(std::uint64_t offset, std::uint64_t n, std::string_view what) const {
    if (offset > b_.size() || n > b_.size() - offset)
      fail("{}: byte {}: the file ends (at {} bytes) inside {}; the file is truncated or not a C3D file", name_, offset, b_.size(), what);
  }
  // Unchecked readers: call need() first.
  [[nodiscard]] std::uint8_t u8(std::uint64_t o) const { return b_[o]; }
  [[nodiscard]] std::int8_t i8(std::uint64_t o) const { return static_cast<std::int8_t>(b_[o]); }
  [[nodiscard]] std::uint16_t u16(std::uint64_t o) const {
    if (processor_ == kMips) return static_cast<std::uint16_t>((b_[o] << 8) | b_[o + 1]);
    return static_cast<std::uint16_t>(b_[o] | (b_[o + 1] << 8));
  }
  [[nodiscard]] std::int16_t i16(std::uint64_t o) const { return static_cast<std::int16_t>(u16(o)); }
  [[nodiscard]] float f32(std::uint64_t o) const {
    if (processor_ == kDec) {
      // VAX F_floating: two little-endian 16-bit words, sign|exponent(8, excess 128)|fraction(7) then
      // the low 16 fraction bits; value = 0.1f x 2^(e-128) = 1.f x 2^(e-129); e = 0 is zero.
      const std::uint32_t w0 = static_cast<std::uint32_t>(b_[o] | (b_[o + 1] << 8));
      const std::uint32_t w1 = static_cast<std::uint32_t>(b_[o + 2] | (b_[o + 3] << 8));
      const int e = static_cast<int>((w0 >> 7) & 0xffu);
      if (e == 0) return 0.0f;
      const double frac = static_cast<double>(((w0 & 0x7fu) << 16) | w1) / 8388608.0;
      const double v = std::ldexp(1.0 + frac, e - 129);
      return static_cast<float>((w0 & 0x8000u) ? -v : v);
    }
    std::uint32_t u;
    if (processor_ == kMips) {
      u = (static_cast<std::uint32_t>(b_[o]) << 24) | (static_cast<std::uint32_t>(b_[o + 1]) << 16) |
          (static_cast<std::uint32_t>(b_[o + 2]) << 8) | b_[o + 3];
    } else {
      u = b_[o] | (static_cast<std::uint32_t>(b_[o + 1]) << 8) | (static_cast<std::uint32_t>(b_[o + 2]) << 16) |
          (static_cast<std::uint32_t>(b_[o + 3]) << 24);
    }
    return std::bit_cast<float>(u);
  }

 private:
  std::span<const std::uint8_t> b_;
  const std::string& name_;
  int processor_ = kIntel;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\0' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\0' || s[b - 1] == '\t')) --b;
  return std::string(s.substr(a, b - a));
}

// The parameters of one file with typed accessors that never fail (defaults instead).
class Params {
 public:
  explicit Params(const C3dParameters& p) : p_(p) {}
  [[nodiscard]] const C3dParameter* find(std::string_view g, std::string_view n) const { return p_.find(g, n); }
  [[nodiscard]] bool has(std::string_view g, std::string_view n) const { return find(g, n) != nullptr; }
  [[nodiscard]] std::optional<double> number(std::string_view g, std::string_view n, std::size_t i = 0) const {
    const C3dParameter* q = find(g, n);
    if (!q || i >= q->numbers.size()) return std::nullopt;
    return q->numbers[i];
  }
  // An int16 count that writers store unsigned when it exceeds 32767.
  [[nodiscard]] std::optional<std::int64_t> count(std::string_view g, std::string_view n) const {
    const C3dParameter* q = find(g, n);
    if (!q || q->numbers.empty() || !std::isfinite(q->numbers[0])) return std::nullopt;
    double v = q->numbers[0];
    if (q->type == 2 && v < 0) v += 65536.0;
    if (v < 0 || v > 4.0e9) return std::nullopt;
    return static_cast<std::int64_t>(v);
  }
  [[nodiscard]] std::string string(std::string_view g, std::string_view n) const {
    const C3dParameter* q = find(g, n);
    if (!q || q->strings.empty()) return {};
    return q->strings[0];
  }
  // base, base2, base3, ... concatenated (LABELS, LABELS2, ...).
  [[nodiscard]] std::vector<std::string> strings(std::string_view g, std::string_view base) const {
    std::vector<std::string> out;
    for (int k = 1; k < 1000; ++k) {
      const std::string n = k == 1 ? std::string(base) : fmt::format("{}{}", base, k);
      const C3dParameter* q = find(g, n);
      if (!q) break;
      out.insert(out.end(), q->strings.begin(), q->strings.end());
    }
    return out;
  }
  [[nodiscard]] std::vector<double> numbers(std::string_view g, std::string_view base) const {
    std::vector<double> out;
    for (int k = 1; k < 1000; ++k) {
      const std::string n = k == 1 ? std::string(base) : fmt::format("{}{}", base, k);
      const C3dParameter* q = find(g, n);
      if (!q) break;
      out.insert(out.end(), q->numbers.begin(), q->numbers.end());
    }
    return out;
  }
  [[nodiscard]] std::string where(std::string_view g, std::string_view n) const {
    const C3dParameter* q = find(g, n);
    if (!q) return fmt::format("{}:{} (absent)", g, n);
    return fmt::format("{}:{} (parameter at byte {})", g, n, q->byte_offset);
  }

 private:
  const C3dParameters& p_;
};

struct UnitFactor {
  double factor = 1.0;
  std::string si_name;
  bool known = false;
};

UnitFactor unit_factor(const std::string& unit) {
  if (auto u = parse_unit(unit)) return {u->to_si, u->si_name, true};
  return {1.0, unit, false};
}

// ---------------------------------------------------------------------------------------------------
// Parameter section

// The bytes a parameter record may use: records never run past the 255 blocks a parameter section can
// have (its block count is one byte), which also bounds what the decoded parameters take in memory.
struct SectionBounds {
  const ByteView& v;
  std::uint64_t end = 0;  // first byte past the section

  void need(std::uint64_t offset, std::uint64_t n, const std::string& what) const {
    v.need(offset, n, what);
    if (offset + n > end)
      fail("{}: byte {}: {} runs past the 255 blocks a C3D parameter section can hold (to byte {}); the parameter section is corrupt",
           v.name(), offset, what, end);
  }
};

// A parameter record's start: its name and where its body (after the "next" word) begins.
struct RecordHead {
  std::uint64_t pos = 0;  // first byte of the record
  bool locked = false;    // a negative name length
  std::string name;       // trimmed, upper case
  std::uint64_t body = 0;
};

// Checks the header's size and key; returns the block the parameter section starts in (1-based).
int parameter_block(const ByteView& v) {
  const std::string& name = v.name();
  if (v.size() < kBlock)
    fail("{}: byte 0: the file has {} bytes, fewer than the 512-byte C3D header; it is empty, truncated or not a C3D file", name, v.size());
  if (v.u8(1) != 0x50) fail("{}: byte 1: 0x{:02x} is not the C3D key 0x50; this is not a C3D file", name, v.u8(1));
  const int pblock = v.u8(0);
  if (pblock < 1) fail("{}: byte 0: the parameter section is said to start in block 0; the header is corrupt", name);
  return pblock;
}

// The processor type (the parameter section's fourth byte), then the header's words in its byte order.
void read_header(ByteView& v, int pblock, C3dParameters& out) {
  const std::uint64_t poff = static_cast<std::uint64_t>(pblock - 1) * kBlock;
  v.need(poff, 4, fmt::format("the parameter section header (block {})", pblock));
  out.processor = v.u8(poff + 3);
  if (out.processor != kIntel && out.processor != kDec && out.processor != kMips)
    fail("{}: byte {}: processor type {} is not 84 (Intel), 85 (DEC) or 86 (SGI/MIPS); the parameter section is corrupt", v.name(),
         poff + 3, out.processor);
  v.set_processor(out.processor);

  out.header_points = v.u16(2);
  out.header_analog_per_frame_total = v.u16(4);
  out.header_first_frame = v.u16(6);
  out.header_last_frame = v.u16(8);
  out.header_scale = v.f32(12);
  out.header_data_block = v.u16(16);
  out.header_analog_samples_per_frame = v.u16(18);
  out.header_rate_hz = v.f32(20);
}

// The `count` values of a numeric parameter at byte q, or its strings (dims[0] characters each).
void read_values(const ByteView& v, std::uint64_t q, std::uint64_t count, C3dParameter& p) {
  if (p.type == -1) {
    const std::uint64_t slen = p.dims.empty() ? 1 : static_cast<std::uint64_t>(p.dims[0]);
    const std::uint64_t nstr = slen == 0 ? 0 : count / slen;
    for (std::uint64_t s = 0; s < nstr; ++s) {
      std::string str;
      for (std::uint64_t c = 0; c < slen; ++c) str += static_cast<char>(v.u8(q + s * slen + c));
      p.strings.push_back(trim(str));
    }
    return;
  }
  const std::uint64_t esize = static_cast<std::uint64_t>(std::abs(p.type));
  p.numbers.reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t o = q + i * esize;
    if (p.type == 1)
      p.numbers.push_back(v.u8(o));
    else if (p.type == 2)
      p.numbers.push_back(v.i16(o));
    else
      p.numbers.push_back(v.f32(o));
  }
}

// A parameter record's body: type, dimensions, data and description.
C3dParameter read_parameter(const SectionBounds& s, const RecordHead& h) {
  const ByteView& v = s.v;
  C3dParameter p;
  p.name = h.name;
  p.locked = h.locked;
  p.byte_offset = static_cast<std::int64_t>(h.pos);
  std::uint64_t q = h.body;
  s.need(q, 2, fmt::format("the type of parameter '{}'", h.name));
  p.type = v.i8(q);
  const int ndims = v.u8(q + 1);
  if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
    fail("{}: byte {}: parameter '{}' has type {}, not -1 (char), 1 (byte), 2 (int16) or 4 (float); the parameter section is corrupt",
         v.name(), q, h.name, p.type);
  q += 2;
  s.need(q, static_cast<std::uint64_t>(ndims), fmt::format("the dimensions of parameter '{}'", h.name));
  std::uint64_t count = 1;
  for (int d = 0; d < ndims; ++d) {
    p.dims.push_back(v.u8(q + static_cast<std::uint64_t>(d)));
    count *= static_cast<std::uint64_t>(p.dims.back());
  }
  q += static_cast<std::uint64_t>(ndims);
  const std::uint64_t esize = static_cast<std::uint64_t>(std::abs(p.type));
  s.need(q, count * esize, fmt::format("the data of parameter '{}'", h.name));
  read_values(v, q, count, p);
  q += count * esize;
  s.need(q, 1, fmt::format("the description of parameter '{}'", h.name));
  const std::uint64_t dlen = v.u8(q);
  s.need(q + 1, dlen, fmt::format("the description of parameter '{}'", h.name));
  for (std::uint64_t i = 0; i < dlen; ++i) p.description += static_cast<char>(v.u8(q + 1 + i));
  p.description = trim(p.description);
  return p;
}

// Records from byte `pos` until a zero name length, a zero "next" offset or byte `limit`; each
// parameter takes its group's name (GROUP<id> for a group without a record). `groups` gets every
// group record's name and description in file order.
std::vector<C3dParameter> read_records(const SectionBounds& s, std::uint64_t pos, std::uint64_t limit,
                                       std::vector<std::pair<std::string, std::string>>& groups) {
  const ByteView& v = s.v;
  std::map<int, std::string> group_names;
  std::vector<std::pair<int, C3dParameter>> pending;
  while (pos + 2 <= limit) {
    const int nchar = v.i8(pos);
    const int id = v.i8(pos + 1);
    if (nchar == 0) break;
    const std::uint64_t len = static_cast<std::uint64_t>(std::abs(nchar));
    s.need(pos + 2, len + 2, "a parameter record's name");
    RecordHead h{pos, nchar < 0, {}, 0};
    for (std::uint64_t i = 0; i < len; ++i) h.name += static_cast<char>(v.u8(pos + 2 + i));
    h.name = upper(trim(h.name));
    const std::uint64_t off_pos = pos + 2 + len;
    const std::uint16_t next = v.u16(off_pos);
    h.body = off_pos + 2;
    if (id == 0) fail("{}: byte {}: parameter record '{}' has group id 0; the parameter section is corrupt", v.name(), pos, h.name);
    if (id < 0) {
      s.need(h.body, 1, fmt::format("the description of group '{}'", h.name));
      const std::uint64_t dlen = v.u8(h.body);
      s.need(h.body + 1, dlen, fmt::format("the description of group '{}'", h.name));
      group_names[-id] = h.name;
      std::string description;
      for (std::uint64_t i = 0; i < dlen; ++i) description += static_cast<char>(v.u8(h.body + 1 + i));
      groups.emplace_back(h.name, trim(description));
    } else {
      pending.emplace_back(id, read_parameter(s, h));
    }
    if (next == 0) break;
    pos = off_pos + next;
  }
  std::vector<C3dParameter> out;
  for (auto& [gid, p] : pending) {
    auto it = group_names.find(gid);
    p.group = it != group_names.end() ? it->second : fmt::format("GROUP{}", gid);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

const C3dParameter* C3dParameters::find(std::string_view group, std::string_view name) const {
  for (const auto& p : parameters)
    if (p.group == group && p.name == name) return &p;
  return nullptr;
}

C3dParameters read_c3d_parameters(std::span<const std::uint8_t> bytes, const std::string& name) {
  ByteView v(bytes, name);
  const int pblock = parameter_block(v);
  C3dParameters out;
  read_header(v, pblock, out);
  // Records run until a zero name length or a zero "next" offset, never into the data section.
  const std::uint64_t poff = static_cast<std::uint64_t>(pblock - 1) * kBlock;
  const SectionBounds section{v, std::min<std::uint64_t>(v.size(), poff + 255 * kBlock)};
  std::uint64_t limit = section.end;
  if (out.header_data_block > pblock)
    limit = std::min<std::uint64_t>(limit, static_cast<std::uint64_t>(out.header_data_block - 1) * kBlock);
  out.parameters = read_records(section, poff + 4, limit, out.groups);
  return out;
}

namespace {

// ---------------------------------------------------------------------------------------------------
// Reader

// The file being read: its bytes in its processor's format, its parameters, and the name messages give.
struct C3dFile {
  const std::string& name;
  const C3dParameters& raw;
  Params params;
  ByteView v;
};

// How the data section is laid out. The header's point and analog counts define the byte layout.
struct DataLayout {
  std::int64_t points = 0;            // 3-D points per frame
  std::int64_t analog_words = 0;      // analog values per frame, every channel and sample
  std::int64_t channels = 0;          // analog channels
  std::int64_t analog_per_frame = 0;  // samples of each channel per frame
  double scale = 0;                   // POINT:SCALE; negative: float storage
  bool is_float = false;
  double rate_hz = 0;                // frame rate
  std::int64_t first = 0, last = 0;  // the file's numbers of the first and last frame
  int frames = 0;
  std::uint64_t data_start = 0;  // byte of the first frame
  std::uint64_t word = 0;        // bytes per stored value
  std::uint64_t frame_bytes = 0;
};

// Points and analog values per frame from the header (they define the byte layout), the analog
// channels from ANALOG:USED or else the header.
void read_counts(const C3dFile& file, DataLayout& L, Diagnostics& diag) {
  const Params& P = file.params;
  const C3dParameters& raw = file.raw;
  L.points = raw.header_points;
  L.analog_words = raw.header_analog_per_frame_total;
  if (auto used = P.count("POINT", "USED"); used && *used != L.points)
    diag.warn("c3d_point_count", fmt::format("{}: header says {} points per frame but {} says {}; using the header", file.name, L.points,
                                             P.where("POINT", "USED"), *used));
  L.channels = P.count("ANALOG", "USED").value_or(0);
  if (L.channels == 0 && L.analog_words > 0 && raw.header_analog_samples_per_frame > 0)
    L.channels = L.analog_words / raw.header_analog_samples_per_frame;
  if (L.channels > 0 && L.analog_words > 0) {
    if (L.analog_words % L.channels != 0)
      fail(
          "{}: byte 4: the header's {} analog values per frame are not a whole number of samples of the {} channels in {}; the file is "
          "corrupt",
          file.name, L.analog_words, L.channels, P.where("ANALOG", "USED"));
    L.analog_per_frame = L.analog_words / L.channels;
  } else {
    if (L.analog_words > 0)
      diag.warn("c3d_analog_layout", fmt::format("{}: header reserves {} analog values per frame but no analog channels are "
                                                 "declared; they are skipped",
                                                 file.name, L.analog_words));
    L.channels = 0;
  }
}

// POINT:SCALE (its sign chooses float or integer storage) and POINT:RATE, each else the header's.
void read_scale_and_rate(const C3dFile& file, DataLayout& L, Trial& t) {
  const Params& P = file.params;
  const C3dParameters& raw = file.raw;
  double scale = P.number("POINT", "SCALE").value_or(raw.header_scale);
  if (!std::isfinite(scale) || scale == 0.0) scale = raw.header_scale;
  if (!std::isfinite(scale) || scale == 0.0)
    fail("{}: byte 12: POINT:SCALE is {} (the header and the parameter agree it is unusable); the file is corrupt", file.name, scale);
  L.scale = scale;
  L.is_float = scale < 0;
  t.metadata["storage"] = L.is_float ? "float" : "integer";
  if ((raw.header_scale < 0) != L.is_float && std::isfinite(raw.header_scale) && raw.header_scale != 0)
    t.diagnostics.warn("c3d_scale_sign", fmt::format("{}: header scale {} and {} {} disagree on float storage; using the parameter",
                                                     file.name, raw.header_scale, P.where("POINT", "SCALE"), scale));

  double rate = P.number("POINT", "RATE").value_or(raw.header_rate_hz);
  if (!(rate > 0) || !std::isfinite(rate)) rate = raw.header_rate_hz;
  if (!(rate > 0) || !std::isfinite(rate) || rate > 1e7)
    fail("{}: byte 20: the frame rate is {} Hz (header and POINT:RATE); it must be a positive number", file.name, rate);
  L.rate_hz = rate;
}

// A 32-bit frame number from TRIAL:ACTUAL_START_FIELD/END_FIELD (low word, high word), -1 if unusable.
std::int64_t trial_field(const C3dParameter& p) {
  auto word16 = [](double d) -> std::int64_t {
    if (!(d > -32769.0 && d < 65536.0)) return -1;
    return static_cast<std::int64_t>(d < 0 ? d + 65536.0 : d);
  };
  const std::int64_t lo = word16(p.numbers[0]), hi = word16(p.numbers[1]);
  return lo < 0 || hi < 0 ? -1 : lo + 65536 * hi;
}

// Frames: header words 4-5, or TRIAL:ACTUAL_START_FIELD/END_FIELD (32 bits in two words) for long
// trials. Returns the number of frames the file claims.
std::int64_t read_frame_range(const C3dFile& file, DataLayout& L, Diagnostics& diag) {
  const Params& P = file.params;
  L.first = file.raw.header_first_frame;
  L.last = file.raw.header_last_frame;
  const C3dParameter* ts = P.find("TRIAL", "ACTUAL_START_FIELD");
  const C3dParameter* te = P.find("TRIAL", "ACTUAL_END_FIELD");
  if (ts && te && ts->numbers.size() >= 2 && te->numbers.size() >= 2) {
    const std::int64_t s = trial_field(*ts), e = trial_field(*te);
    if (e >= s && s >= 0) {
      L.first = s;
      L.last = e;
    }
  }
  std::int64_t frames = L.last >= L.first ? L.last - L.first + 1 : 0;
  if (auto pf = P.count("POINT", "FRAMES"); pf && *pf != frames) {
    if (frames == 65535 - L.first + 1 || file.raw.header_last_frame == 65535)
      frames = *pf;
    else
      diag.warn("c3d_frame_count", fmt::format("{}: header frames {}-{} ({}) disagree with {} = {}; using the header", file.name, L.first,
                                               L.last, frames, P.where("POINT", "FRAMES"), *pf));
  }
  return frames;
}

// Where the data section starts and how long a frame is. A file that ends early (a crashed capture)
// keeps the whole frames present, with the warning c3d.truncated; a partial last frame is dropped.
void locate_frames(const C3dFile& file, std::int64_t frames, DataLayout& L, Diagnostics& diag) {
  const ByteView& v = file.v;
  std::int64_t data_block = file.raw.header_data_block;
  if (data_block == 0) data_block = file.params.count("POINT", "DATA_START").value_or(0);
  if (data_block < 1) fail("{}: byte 16: the data section is said to start in block 0; the header is corrupt", file.name);
  L.data_start = static_cast<std::uint64_t>(data_block - 1) * kBlock;
  L.word = L.is_float ? 4 : 2;
  L.frame_bytes = static_cast<std::uint64_t>(L.points * 4 + L.analog_words) * L.word;
  if (L.frame_bytes == 0) frames = 0;
  if (frames > 0) {
    if (L.data_start > v.size())
      fail("{}: byte 16: the data section starts at byte {}, past the end of the file ({} bytes); the file is truncated", file.name,
           L.data_start, v.size());
    const std::uint64_t available = (v.size() - L.data_start) / L.frame_bytes;
    if (available < static_cast<std::uint64_t>(frames)) {
      const std::uint64_t end_byte = L.data_start + available * L.frame_bytes;
      if (available == 0)
        fail("{}: byte {}: the file ends inside frame 1 of {} (data start at byte {}, {} bytes per frame); the file is truncated", file.name,
             end_byte, frames, L.data_start, L.frame_bytes);
      diag.warn("c3d.truncated",
                fmt::format("{}: byte {}: the header says {} frames but only {} are present: the file ends inside frame {} (data start at "
                            "byte {}, {} bytes per frame); the file is truncated (an interrupted capture?). Reading the {} whole frames "
                            "(a partial last frame is dropped); --strict refuses the file",
                            file.name, end_byte, frames, available, available + 1, L.data_start, L.frame_bytes, available),
                static_cast<std::int64_t>(available), file.name);
      frames = static_cast<std::int64_t>(available);
      L.last = L.first + frames - 1;
    }
  }
  if (frames > std::numeric_limits<int>::max())
    fail("{}: byte 8: {} frames are more than this reader handles ({})", file.name, frames, std::numeric_limits<int>::max());
  L.frames = static_cast<int>(frames);
}

DataLayout read_layout(const C3dFile& file, Trial& t) {
  DataLayout L;
  read_counts(file, L, t.diagnostics);
  read_scale_and_rate(file, L, t);
  const std::int64_t frames = read_frame_range(file, L, t.diagnostics);
  locate_frames(file, frames, L, t.diagnostics);
  return L;
}

// POINT:UNITS: its name (mm when it is not a length unit) and its factor to m.
struct PointUnits {
  std::string name;
  double to_m = 1e-3;
};

PointUnits read_point_units(const C3dFile& file, Trial& t) {
  PointUnits u{file.params.string("POINT", "UNITS"), 1e-3};
  if (auto f = length_to_m(u.name)) {
    u.to_m = *f;
  } else {
    t.diagnostics.warn("c3d_point_units", fmt::format("{}: {} is '{}', not a length unit; assuming mm", file.name,
                                                      file.params.where("POINT", "UNITS"), u.name));
    u.name = "mm";
  }
  t.metadata["point_units"] = u.name;
  return u;
}

// POINT:LABELS (LABELS2, ...) for every point; the missing and the empty are point_<n>.
std::vector<std::string> read_point_labels(const C3dFile& file, std::int64_t points, Diagnostics& diag) {
  std::vector<std::string> labels = file.params.strings("POINT", "LABELS");
  if (static_cast<std::int64_t>(labels.size()) < points) {
    if (points > 0 && labels.size() < static_cast<std::size_t>(points))
      diag.warn("c3d_labels", fmt::format("{}: {} names {} of the {} points; the rest are called point_<n>", file.name,
                                          file.params.where("POINT", "LABELS"), labels.size(), points));
    for (auto i = static_cast<std::int64_t>(labels.size()); i < points; ++i) labels.push_back(fmt::format("point_{}", i + 1));
  }
  labels.resize(static_cast<std::size_t>(points));
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i].empty()) labels[i] = fmt::format("point_{}", i + 1);
  return labels;
}

// Vendor model outputs stored as points: the POINT list naming them, the POINT parameter with their
// unit, their kind, and the unit when that parameter is absent.
struct DerivedKind {
  const char* group_key;
  const char* units_key;
  const char* kind;
  const char* default_unit;
};
constexpr std::array<DerivedKind, 6> kDerivedKinds{{{"ANGLES", "ANGLE_UNITS", "angle", "deg"},
                                                    {"FORCES", "FORCE_UNITS", "force", "N"},
                                                    {"MOMENTS", "MOMENT_UNITS", "moment", "Nmm"},
                                                    {"POWERS", "POWER_UNITS", "power", "W"},
                                                    {"SCALARS", "SCALAR_UNITS", "scalar", ""},
                                                    {"REACTIONS", "REACTION_UNITS", "reaction", "N"}}};

// Which points are a vendor model's outputs rather than markers: label -> index in kDerivedKinds.
std::map<std::string, std::size_t> derived_kinds(const Params& P) {
  std::map<std::string, std::size_t> kind_of;
  for (std::size_t k = 0; k < kDerivedKinds.size(); ++k)
    for (const auto& l : P.strings("POINT", kDerivedKinds[k].group_key))
      if (!l.empty()) kind_of.emplace(l, k);
  return kind_of;
}

// Subject prefix: SUBJECTS:LABEL_PREFIXES, else a "Name:" shared by every label.
std::string subject_prefix(const Params& P, const std::vector<std::string>& labels) {
  for (const auto& pf : P.strings("SUBJECTS", "LABEL_PREFIXES")) {
    if (pf.empty()) continue;
    if (std::any_of(labels.begin(), labels.end(), [&](const std::string& l) { return l.starts_with(pf) && l.size() > pf.size(); }))
      return pf;
  }
  if (!labels.empty()) {
    const auto colon = labels[0].find(':');
    if (colon != std::string::npos && colon > 0) {
      const std::string cand = labels[0].substr(0, colon + 1);
      if (std::all_of(labels.begin(), labels.end(), [&](const std::string& l) { return l.starts_with(cand) && l.size() > cand.size(); }))
        return cand;
    }
  }
  return {};
}

// Where each stored point goes: a marker or a derived point (-1 in the index it does not use).
struct PointMap {
  std::vector<int> marker_index, derived_index;
  std::vector<double> derived_factor;  // per derived point, its file unit to SI
  double to_m = 1e-3;                  // POINT:UNITS to m
};

// Sorts the points into markers and derived points, names them without the subject prefix and
// sizes the trial's markers and derived points for the layout's frames.
PointMap map_points(const C3dFile& file, const DataLayout& L, Trial& t) {
  const Params& P = file.params;
  const PointUnits units = read_point_units(file, t);
  const std::vector<std::string> labels = read_point_labels(file, L.points, t.diagnostics);
  const std::map<std::string, std::size_t> kind_of = derived_kinds(P);
  const std::string prefix = subject_prefix(P, labels);
  auto strip = [&](const std::string& l) { return !prefix.empty() && l.starts_with(prefix) ? l.substr(prefix.size()) : l; };

  PointMap map;
  map.to_m = units.to_m;
  map.marker_index.assign(labels.size(), -1);
  map.derived_index.assign(labels.size(), -1);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    auto it = kind_of.find(labels[i]);
    if (it == kind_of.end()) it = kind_of.find(strip(labels[i]));
    if (it == kind_of.end()) {
      map.marker_index[i] = static_cast<int>(t.markers.labels.size());
      t.markers.labels.push_back(strip(labels[i]));
      continue;
    }
    const DerivedKind& k = kDerivedKinds[it->second];
    std::string unit = P.has("POINT", k.units_key) ? P.string("POINT", k.units_key) : std::string(k.default_unit);
    if (std::string_view(k.kind) == "scalar" && unit.empty()) unit = units.name;
    const UnitFactor uf = unit_factor(unit);
    map.derived_index[i] = t.derived_points.points();
    t.derived_points.labels.push_back(strip(labels[i]));
    t.derived_points.kinds.emplace_back(k.kind);
    t.derived_points.units.push_back(uf.si_name);
    map.derived_factor.push_back(uf.factor);
  }
  t.markers.subject_prefix = prefix;
  t.markers.rate_hz = L.rate_hz;
  t.markers.first_frame = L.first;
  t.markers.resize(L.frames, t.markers.markers(), true);
  t.derived_points.values.assign(static_cast<std::size_t>(L.frames) * map.derived_factor.size(), Vec3::Constant(kNaN));
  return map;
}

// Analog channels: value = (raw - offset) * scale, with ANALOG:GEN_SCALE in the scale, in the file's
// unit; values holds every sample once the data section is decoded.
struct AnalogChannels {
  std::vector<double> scale, offset;
  bool unsigned_words = false;  // ANALOG:FORMAT UNSIGNED
  std::vector<std::string> labels, units, descriptions;
  double rate_hz = 0;
  Eigen::MatrixXd values;  // samples x channels, the file's units
};

AnalogChannels read_analog_channels(const C3dFile& file, const DataLayout& L, Diagnostics& diag) {
  const Params& P = file.params;
  const std::vector<double> ascale = P.numbers("ANALOG", "SCALE");
  const std::vector<double> aoffset = P.numbers("ANALOG", "OFFSET");
  double gen_scale = P.number("ANALOG", "GEN_SCALE").value_or(1.0);
  if (!std::isfinite(gen_scale)) gen_scale = 1.0;
  AnalogChannels a;
  a.unsigned_words = upper(P.string("ANALOG", "FORMAT")) == "UNSIGNED";
  a.labels = P.strings("ANALOG", "LABELS");
  a.units = P.strings("ANALOG", "UNITS");
  a.descriptions = P.strings("ANALOG", "DESCRIPTIONS");
  const std::int64_t channels = L.channels;
  if (channels > 0 && (static_cast<std::int64_t>(ascale.size()) < channels))
    diag.warn("c3d_analog_scale", fmt::format("{}: {} has {} values for {} channels; the rest use scale 1", file.name,
                                              P.where("ANALOG", "SCALE"), ascale.size(), channels));
  a.scale.resize(static_cast<std::size_t>(channels));
  a.offset.resize(static_cast<std::size_t>(channels));
  for (std::size_t c = 0; c < a.scale.size(); ++c) {
    a.scale[c] = (c < ascale.size() && std::isfinite(ascale[c]) ? ascale[c] : 1.0) * gen_scale;
    double o = c < aoffset.size() && std::isfinite(aoffset[c]) ? aoffset[c] : 0.0;
    if (a.unsigned_words && o < 0) o += 65536.0;
    a.offset[c] = o;
  }
  a.labels.resize(static_cast<std::size_t>(channels));
  a.units.resize(static_cast<std::size_t>(channels));
  a.descriptions.resize(static_cast<std::size_t>(channels));
  for (std::size_t c = 0; c < a.labels.size(); ++c)
    if (a.labels[c].empty()) a.labels[c] = fmt::format("channel_{}", c + 1);
  a.rate_hz = L.rate_hz * static_cast<double>(L.analog_per_frame);
  if (auto ar = P.number("ANALOG", "RATE"); channels > 0 && ar && std::abs(*ar - a.rate_hz) > 1e-6 * a.rate_hz)
    diag.warn("c3d_analog_rate", fmt::format("{}: {} is {} Hz but the layout gives {} samples per frame at {} Hz; using {} Hz", file.name,
                                             P.where("ANALOG", "RATE"), *ar, L.analog_per_frame, L.rate_hz, a.rate_hz));
  return a;
}

// The data section's points: markers in m, derived points in SI.
void decode_points(const C3dFile& file, const DataLayout& L, const PointMap& map, Trial& t) {
  const ByteView& v = file.v;
  const double scale = L.scale;
  const double res_scale = std::abs(scale);
  const int nmarkers = t.markers.markers();
  for (int f = 0; f < L.frames; ++f) {
    const std::uint64_t base = L.data_start + static_cast<std::uint64_t>(f) * L.frame_bytes;
    for (std::int64_t p = 0; p < L.points; ++p) {
      const std::uint64_t o = base + static_cast<std::uint64_t>(p) * 4 * L.word;
      double x, y, z, w;
      if (L.is_float) {
        x = v.f32(o);
        y = v.f32(o + 4);
        z = v.f32(o + 8);
        w = v.f32(o + 12);
      } else {
        x = v.i16(o) * scale;
        y = v.i16(o + 2) * scale;
        z = v.i16(o + 4) * scale;
        w = v.i16(o + 6);
      }
      // Residual word: negative = invalid; low byte x |scale| = residual; high byte = camera mask.
      const bool invalid = !(w >= 0) || (x == 0 && y == 0 && z == 0) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z);
      const double residual = w >= 0 && w < 65536.0 ? static_cast<double>(static_cast<int>(w) & 0xff) * res_scale : kNaN;
      const auto pi = static_cast<std::size_t>(p);
      if (map.marker_index[pi] >= 0) {
        if (invalid) continue;
        t.markers.at(f, map.marker_index[pi]) = Vec3(x, y, z) * map.to_m;
        const auto slot = static_cast<std::size_t>(f) * static_cast<std::size_t>(nmarkers) + static_cast<std::size_t>(map.marker_index[pi]);
        t.markers.residuals[slot] = residual * map.to_m;
      } else if (!(w < 0) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) {
        const auto d = static_cast<std::size_t>(map.derived_index[pi]);
        t.derived_points.values[static_cast<std::size_t>(f) * map.derived_factor.size() + d] = Vec3(x, y, z) * map.derived_factor[d];
      }
    }
  }
}

// The data section's analog samples (samples x channels) in the file's units.
Eigen::MatrixXd decode_analog(const ByteView& v, const DataLayout& L, const AnalogChannels& a) {
  const std::int64_t channels = L.channels;
  const std::int64_t nsamples = static_cast<std::int64_t>(L.frames) * L.analog_per_frame;
  Eigen::MatrixXd values(nsamples, channels);
  for (int f = 0; f < L.frames; ++f) {
    const std::uint64_t base = L.data_start + static_cast<std::uint64_t>(f) * L.frame_bytes;
    const std::uint64_t abase = base + static_cast<std::uint64_t>(L.points) * 4 * L.word;
    for (std::int64_t s = 0; s < L.analog_per_frame; ++s) {
      const std::int64_t row = static_cast<std::int64_t>(f) * L.analog_per_frame + s;
      for (std::int64_t c = 0; c < channels; ++c) {
        const std::uint64_t o = abase + static_cast<std::uint64_t>(s * channels + c) * L.word;
        double rawv;
        if (L.is_float)
          rawv = v.f32(o);
        else
          rawv = a.unsigned_words ? static_cast<double>(v.u16(o)) : static_cast<double>(v.i16(o));
        const auto ci = static_cast<std::size_t>(c);
        values(row, c) = (rawv - a.offset[ci]) * a.scale[ci];
      }
    }
  }
  return values;
}

// ---------------------------------------------------------------------------------------------------
// Force plates

// The FORCE_PLATFORM parameters and the analog channels (in the file's units) the plates use.
struct PlateSource {
  const Params& P;
  std::vector<double> type, corners, origin;
  const C3dParameter* channel;
  const C3dParameter* cal_matrix;
  const AnalogChannels& analog;
  double to_m;  // POINT:UNITS to m: corners, origins, and moments whose unit is not stated
};

// Why a plate is not read, and whether the later plates cannot be read either.
struct PlateSkip {
  std::string why;
  bool later_too = false;
  const char* code = "c3d_force_plate";  // the warning's code
};

int plate_channel_count(int type) {
  return type == 3 ? 8 : 6;
}

// FORCE_PLATFORM:TYPE, CORNERS and ORIGIN of plate i.
std::optional<PlateSkip> plate_geometry(const PlateSource& s, std::size_t i, ForcePlate& fp) {
  if (i >= s.type.size()) return PlateSkip{fmt::format("{} has no entry for it", s.P.where("FORCE_PLATFORM", "TYPE")), true};
  const double type_d = s.type[i];
  if (!(type_d >= 1 && type_d <= 4)) return PlateSkip{fmt::format("type {} is not supported (types 1, 2, 3 and 4 are)", type_d)};
  fp.type = static_cast<int>(type_d);
  fp.rate_hz = s.analog.rate_hz;
  if (s.corners.size() < 12 * (i + 1))
    return PlateSkip{fmt::format("{} has no corners for it", s.P.where("FORCE_PLATFORM", "CORNERS")), true};
  for (std::size_t c = 0; c < 4; ++c)
    fp.corners_W[c] = Vec3(s.corners[12 * i + 3 * c], s.corners[12 * i + 3 * c + 1], s.corners[12 * i + 3 * c + 2]) * s.to_m;
  if (s.origin.size() >= 3 * (i + 1)) fp.origin_P = Vec3(s.origin[3 * i], s.origin[3 * i + 1], s.origin[3 * i + 2]) * s.to_m;
  // Junk corners would give forces in a meaningless frame and centres of pressure anywhere.
  if (auto problem = plate_corners_problem(fp.corners_W))
    return PlateSkip{fmt::format("its corners in {} are not a force plate: {}; its forces and centres of pressure would be meaningless, "
                                 "so it is left out (fix the corners, or re-export the trial from the capture software)",
                                 s.P.where("FORCE_PLATFORM", "CORNERS"), *problem),
                     false, "plates.corners"};
  if (!fp.origin_P.allFinite()) return PlateSkip{"its ORIGIN is not finite numbers"};
  return std::nullopt;
}

// FORCE_PLATFORM:CHANNEL of plate i. A channel belongs to one plate (`used` holds those taken); this
// also bounds the memory plates take by the analog data.
std::optional<PlateSkip> plate_channels(const PlateSource& s, std::size_t i, std::set<int>& used, ForcePlate& fp) {
  const C3dParameter* pchannel = s.channel;
  const std::int64_t channels = s.analog.values.cols();
  const int nch = plate_channel_count(fp.type);
  const int stride = pchannel && !pchannel->dims.empty() ? pchannel->dims[0] : nch;
  if (!pchannel || stride < nch || pchannel->numbers.size() < static_cast<std::size_t>(stride) * (i + 1))
    return PlateSkip{fmt::format("{} does not list {} channels for it", s.P.where("FORCE_PLATFORM", "CHANNEL"), nch), true};
  for (int k = 0; k < nch; ++k) {
    const double c = pchannel->numbers[static_cast<std::size_t>(stride) * i + static_cast<std::size_t>(k)];
    if (!(c >= 1 && c <= static_cast<double>(channels)))
      return PlateSkip{
          fmt::format("{} entry {} is {}, not an analog channel 1..{}", s.P.where("FORCE_PLATFORM", "CHANNEL"), k + 1, c, channels)};
    const int ch0 = static_cast<int>(c) - 1;
    if (!used.insert(ch0).second)
      return PlateSkip{fmt::format("{} gives it analog channel {}, which an earlier plate already uses",
                                   s.P.where("FORCE_PLATFORM", "CHANNEL"), ch0 + 1)};
    fp.channels.push_back(ch0);
  }
  return std::nullopt;
}

// Type 4: plate i's 6x6 FORCE_PLATFORM:CAL_MATRIX (column-major, dims[0] x dims[1] per plate).
std::optional<PlateSkip> plate_calibration(const PlateSource& s, std::size_t i, ForcePlate& fp) {
  const C3dParameter* pcal = s.cal_matrix;
  const bool has = pcal && pcal->dims.size() >= 2 && pcal->dims[0] >= 6 && pcal->dims[1] >= 6 &&
                   pcal->numbers.size() >= static_cast<std::size_t>(pcal->dims[0] * pcal->dims[1]) * (i + 1);
  if (!has) return PlateSkip{fmt::format("type 4 needs a 6x6 {} entry", s.P.where("FORCE_PLATFORM", "CAL_MATRIX"))};
  const std::size_t ld = static_cast<std::size_t>(pcal->dims[0]);
  const std::size_t per_plate = ld * static_cast<std::size_t>(pcal->dims[1]);
  fp.cal_matrix.resize(6, 6);
  for (std::size_t r = 0; r < 6; ++r)
    for (std::size_t c = 0; c < 6; ++c)
      fp.cal_matrix(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = pcal->numbers[per_plate * i + c * ld + r];
  if (!fp.cal_matrix.allFinite()) return PlateSkip{"its CAL_MATRIX has non-finite entries"};
  return std::nullopt;
}

// Per-channel factors to SI. Moments whose unit is not stated are in N x POINT:UNITS.
std::array<double, 8> channel_factors(const PlateSource& s, const ForcePlate& fp) {
  std::array<double, 8> factor{};
  for (int k = 0; k < plate_channel_count(fp.type); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const std::optional<UnitInfo> u = parse_unit(s.analog.units[static_cast<std::size_t>(fp.channels[ks])]);
    const bool moment_slot = (fp.type == 2 && k >= 3) || (fp.type == 1 && k == 5);
    const bool length_slot = fp.type == 1 && (k == 3 || k == 4);
    const UnitKind want = moment_slot ? UnitKind::kTorque : (length_slot ? UnitKind::kLength : UnitKind::kForce);
    const double fallback = (moment_slot || length_slot) ? s.to_m : 1.0;
    factor[ks] = fp.type == 4 ? 1.0 : (u && u->kind == want ? u->to_si : fallback);
  }
  return factor;
}

// The plate's force and moment at every analog sample.
void plate_wrench(const PlateSource& s, const std::array<double, 8>& factor, ForcePlate& fp) {
  const Eigen::MatrixXd& analog = s.analog.values;
  const std::int64_t nsamples = analog.rows();
  const int nch = plate_channel_count(fp.type);
  std::vector<Vec3> F(static_cast<std::size_t>(nsamples)), M(static_cast<std::size_t>(nsamples));
  std::array<double, 8> ch{};
  for (std::int64_t j = 0; j < nsamples; ++j) {
    for (int k = 0; k < nch; ++k)
      ch[static_cast<std::size_t>(k)] = analog(j, fp.channels[static_cast<std::size_t>(k)]) * factor[static_cast<std::size_t>(k)];
    const auto js = static_cast<std::size_t>(j);
    wrench_from_channels(fp.type, ch.data(), fp.origin_P, fp.cal_matrix, F[js], M[js]);
    if (fp.type == 4) M[js] *= s.to_m;  // the calibrated moments are in N x POINT:UNITS
  }
  set_plate_wrench(fp, F, M);
}

std::optional<PlateSkip> read_force_plate(const PlateSource& s, std::size_t i, std::set<int>& used_channels, ForcePlate& fp) {
  if (auto skip = plate_geometry(s, i, fp)) return skip;
  if (auto skip = plate_channels(s, i, used_channels, fp)) return skip;
  if (fp.type == 4)
    if (auto skip = plate_calibration(s, i, fp)) return skip;
  const std::array<double, 8> factor = channel_factors(s, fp);
  set_plate_geometry(fp);
  if (!fp.R_WP.allFinite()) return PlateSkip{"its corners do not span a plane"};
  plate_wrench(s, factor, fp);
  return std::nullopt;
}

// Force plates, from the analog channels in the file's units. A plate that cannot be read is
// reported and left out.
void read_force_plates(const C3dFile& file, const AnalogChannels& analog, double to_m, Trial& t) {
  const Params& P = file.params;
  const PlateSource s{P,
                      P.numbers("FORCE_PLATFORM", "TYPE"),
                      P.numbers("FORCE_PLATFORM", "CORNERS"),
                      P.numbers("FORCE_PLATFORM", "ORIGIN"),
                      P.find("FORCE_PLATFORM", "CHANNEL"),
                      P.find("FORCE_PLATFORM", "CAL_MATRIX"),
                      analog,
                      to_m};
  const std::int64_t nplates = analog.values.cols() > 0 ? P.count("FORCE_PLATFORM", "USED").value_or(0) : 0;
  std::set<int> used_channels;
  for (std::int64_t i = 0; i < nplates; ++i) {
    ForcePlate fp;
    const std::optional<PlateSkip> skip = read_force_plate(s, static_cast<std::size_t>(i), used_channels, fp);
    if (!skip) {
      t.force_plates.push_back(std::move(fp));
      continue;
    }
    t.diagnostics.warn(skip->code, fmt::format("{}: force plate {} skipped: {}", file.name, i + 1, skip->why), -1,
                       fmt::format("plate {}", i + 1));
    if (skip->later_too) break;
  }
}

// ---------------------------------------------------------------------------------------------------
// Analog channels in SI, events, the vertical axis and the metadata

AnalogData analog_in_si(AnalogChannels&& a) {
  const std::int64_t channels = a.values.cols();
  AnalogData out;
  out.rate_hz = channels > 0 ? a.rate_hz : 0.0;
  out.labels = std::move(a.labels);
  out.descriptions = std::move(a.descriptions);
  out.units.resize(static_cast<std::size_t>(channels));
  out.values = std::move(a.values);
  for (std::int64_t c = 0; c < channels; ++c) {
    const auto ci = static_cast<std::size_t>(c);
    const UnitFactor uf = unit_factor(a.units[ci]);
    out.units[ci] = uf.si_name;
    if (uf.factor != 1.0) out.values.col(c) *= uf.factor;
  }
  return out;
}

// Events: EVENT:TIMES holds (minutes, seconds) pairs of capture time.
void read_events(const C3dFile& file, Trial& t) {
  const Params& P = file.params;
  const auto used = P.count("EVENT", "USED");
  if (!used || *used <= 0) return;
  const std::vector<std::string> el = P.strings("EVENT", "LABELS"), ec = P.strings("EVENT", "CONTEXTS"),
                                 ed = P.strings("EVENT", "DESCRIPTIONS"), es = P.strings("EVENT", "SUBJECTS");
  const std::vector<double> times = P.numbers("EVENT", "TIMES"), icons = P.numbers("EVENT", "ICON_IDS");
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(*used), times.size() / 2);
  if (n < static_cast<std::size_t>(*used))
    t.diagnostics.warn("c3d_events", fmt::format("{}: {} says {} events but {} holds {}; reading {}", file.name, P.where("EVENT", "USED"),
                                                 *used, P.where("EVENT", "TIMES"), times.size() / 2, n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(times[2 * i]) || !std::isfinite(times[2 * i + 1]) || std::abs(times[2 * i]) > 1e6) {
      t.diagnostics.warn("c3d_events",
                         fmt::format("{}: event {} in {} has no usable time; skipped", file.name, i + 1, P.where("EVENT", "TIMES")));
      continue;
    }
    Event e;
    e.label = i < el.size() ? el[i] : "";
    e.context = i < ec.size() ? ec[i] : "";
    e.description = i < ed.size() ? ed[i] : "";
    e.subject = i < es.size() ? es[i] : "";
    e.icon_id = i < icons.size() && std::isfinite(icons[i]) ? static_cast<int>(std::clamp(icons[i], -32768.0, 32767.0)) : 0;
    e.time_s = 60.0 * times[2 * i] + times[2 * i + 1] - t.markers.start_time_s();
    t.events.push_back(std::move(e));
  }
}

// Vertical axis: the force plates' surface normal when they have one, else POINT:Y_SCREEN, the axis
// drawn upwards on screen (axes.h). A y-up trial is turned z up.
void apply_up_axis(const C3dFile& file, UpAxis requested, Trial& t) {
  std::optional<UpAxis> meta_up;
  const std::string yscreen = upper(file.params.string("POINT", "Y_SCREEN"));
  if (yscreen == "+Z")
    meta_up = UpAxis::kZ;
  else if (yscreen == "+Y")
    meta_up = UpAxis::kY;
  else if (!yscreen.empty())
    t.diagnostics.info("c3d_screen_axes", fmt::format("{}: {} is '{}'; only +Y and +Z are understood as up", file.name,
                                                      file.params.where("POINT", "Y_SCREEN"), yscreen));
  std::string reason;
  const UpAxis up = resolve_up_axis(requested, meta_up, &t.markers, t.force_plates, UpAxis::kZ, reason, t.diagnostics, file.name);
  t.metadata["up_axis"] = reason;
  if (up == UpAxis::kY) {
    const Mat3 R = R_world_from_file(up);
    rotate_markers(t.markers, R);
    for (auto& fp : t.force_plates) rotate_force_plate(fp, R);
  }
}

// The recording's manufacturer and software, and the subject's name, mass and height.
void read_subject_metadata(const Params& P, Trial& t) {
  if (auto s = P.string("MANUFACTURER", "COMPANY"); !s.empty()) t.metadata["manufacturer"] = s;
  if (auto s = P.string("MANUFACTURER", "SOFTWARE"); !s.empty()) t.metadata["software"] = s;
  if (auto names = P.strings("SUBJECTS", "NAMES"); !names.empty() && !names[0].empty()) t.metadata["subject"] = names[0];
  // Vicon's subject anthropometrics: PROCESSING:Bodymass in kg, Height in mm (in m when under 3).
  if (auto m = P.number("PROCESSING", "BODYMASS"); m && std::isfinite(*m) && *m >= 1.0 && *m <= 500.0)
    t.metadata["subject_mass_kg"] = format_number(*m);
  if (auto h = P.number("PROCESSING", "HEIGHT"); h && std::isfinite(*h) && *h > 0.0) {
    const double m = *h > 3.0 ? *h / 1000.0 : *h;
    if (m >= 0.3 && m <= 3.0) t.metadata["subject_height_m"] = format_number(m);
  }
}

// Every group with its parameters, in file order: the group records first, then groups that only
// their parameters name (GROUP<id>).
std::vector<C3dGroup> c3d_groups(const C3dParameters& raw) {
  std::vector<C3dGroup> out;
  std::map<std::string, std::size_t> index;
  auto group = [&](const std::string& name, const std::string& description) -> C3dGroup& {
    auto [it, fresh] = index.emplace(name, out.size());
    if (fresh) out.push_back({name, description, {}});
    return out[it->second];
  };
  for (const auto& [name, description] : raw.groups) group(name, description);
  for (const C3dParameter& p : raw.parameters) group(p.group, "").parameters.push_back(p);
  return out;
}

}  // namespace

Trial read_c3d_bytes(std::span<const std::uint8_t> bytes, const std::string& name, const ReadOptions& options) {
  const C3dParameters raw = read_c3d_parameters(bytes, name);
  C3dFile file{name, raw, Params(raw), ByteView(bytes, name)};
  file.v.set_processor(raw.processor);

  Trial t;
  t.source_path = name;
  t.diagnostics.set_strict(options.strict);
  t.metadata["format"] = "c3d";
  t.metadata["processor"] = processor_name(raw.processor);

  const DataLayout layout = read_layout(file, t);
  const PointMap points = map_points(file, layout, t);
  AnalogChannels analog = read_analog_channels(file, layout, t.diagnostics);
  decode_points(file, layout, points, t);
  analog.values = decode_analog(file.v, layout, analog);
  read_force_plates(file, analog, points.to_m, t);
  t.analog = analog_in_si(std::move(analog));
  read_events(file, t);
  apply_up_axis(file, options.up, t);
  read_subject_metadata(file.params, t);
  t.c3d_groups = c3d_groups(raw);
  return t;
}

Trial read_c3d(const std::string& path, const ReadOptions& options) {
  const std::string content = read_text_file(path);
  return read_c3d_bytes(std::span(reinterpret_cast<const std::uint8_t*>(content.data()), content.size()), path, options);
}

}  // namespace hdm
