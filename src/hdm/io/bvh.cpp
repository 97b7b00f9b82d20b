#include "hdm/io/bvh.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/input_file.h"

namespace hdm {

namespace {

// Whitespace-separated words with their line numbers.
struct Tokens {
  std::vector<std::string_view> words;
  std::vector<int> lines;
  std::size_t at = 0;
  std::string name;

  [[nodiscard]] bool done() const { return at >= words.size(); }
  [[nodiscard]] int line() const { return lines.empty() ? 0 : lines[std::min(at, lines.size() - 1)]; }
  std::string_view next(const char* what) {
    if (done()) fail("{}: the file ends where {} was expected (line {}); the file is truncated", name, what, line());
    return words[at++];
  }
  void expect(std::string_view word) {
    const int l = line();
    const std::string_view got = next(std::string(word).c_str());
    if (got != word) fail("{}: line {}: expected '{}', found '{}'", name, l, word, got);
  }
  double number(const char* what) {
    const int l = line();
    const std::string_view w = next(what);
    double v = 0.0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size() || !std::isfinite(v))
      fail("{}: line {}: {} '{}' is not a finite number", name, l, what, w);
    return v;
  }
};

Tokens tokenize(std::string_view text, const std::string& name) {
  Tokens t;
  t.name = name;
  int line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    t.words.push_back(text.substr(start, i - start));
    t.lines.push_back(line);
  }
  return t;
}

bool known_channel(std::string_view c) {
  for (const char* k : {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"})
    if (c == k) return true;
  return false;
}

// Deeper than any skeleton: a file nesting joints further is refused rather than read recursively.
constexpr int kMaxDepth = 256;

void parse_joint(Tokens& t, BvhMotion& m, int parent, const std::string& joint_name, bool end_site, int depth) {
  if (depth > kMaxDepth)
    fail("{}: line {}: joint {} is nested {} deep; hdm reads skeletons of at most {} levels", t.name, t.line(), joint_name, depth,
         kMaxDepth);
  BvhJoint j;
  j.name = joint_name;
  j.parent = parent;
  j.end_site = end_site;
  const int index = static_cast<int>(m.joints.size());
  m.joints.push_back(j);
  t.expect("{");
  for (;;) {
    const int l = t.line();
    const std::string_view w = t.next("a joint's OFFSET, CHANNELS, JOINT, End Site or '}'");
    if (w == "}") return;
    if (w == "OFFSET") {
      Vec3 o;
      for (int a = 0; a < 3; ++a) o[a] = t.number("an OFFSET value");
      m.joints[static_cast<std::size_t>(index)].offset = o;
    } else if (w == "CHANNELS") {
      if (end_site) fail("{}: line {}: an End Site has no channels", t.name, l);
      const double n = t.number("the channel count");
      if (n < 0 || n > 6 || n != std::floor(n)) fail("{}: line {}: CHANNELS {} must be a whole number from 0 to 6", t.name, l, n);
      for (int k = 0; k < static_cast<int>(n); ++k) {
        const int lc = t.line();
        const std::string_view c = t.next("a channel name");
        if (!known_channel(c))
          fail("{}: line {}: '{}' is not a BVH channel (Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation); CHANNELS "
               "{} names fewer channels than it counts",
               t.name, lc, c, static_cast<int>(n));
        m.joints[static_cast<std::size_t>(index)].channels.emplace_back(c);
      }
    } else if (w == "JOINT") {
      if (end_site) fail("{}: line {}: an End Site has no joints", t.name, l);
      parse_joint(t, m, index, std::string(t.next("a joint name")), false, depth + 1);
    } else if (w == "End") {
      t.expect("Site");
      parse_joint(t, m, index, m.joints[static_cast<std::size_t>(index)].name + "_end", true, depth + 1);
    } else {
      fail("{}: line {}: unexpected '{}' in joint {} (expected OFFSET, CHANNELS, JOINT, End Site or '}}')", t.name, l, w, joint_name);
    }
  }
}

std::string g10(double v) { return fmt::format("{:.10g}", v); }

}  // namespace

int BvhMotion::channel_count() const {
  int n = 0;
  for (const BvhJoint& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

int BvhMotion::first_channel(int joint) const {
  int n = 0;
  for (int i = 0; i < joint; ++i) n += static_cast<int>(joints[static_cast<std::size_t>(i)].channels.size());
  return n;
}

int BvhMotion::find(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

BvhMotion read_bvh_text(std::string_view text, const std::string& name) {
  Tokens t = tokenize(text, name);
  BvhMotion m;
  t.expect("HIERARCHY");
  t.expect("ROOT");
  parse_joint(t, m, -1, std::string(t.next("the root's name")), false, 0);
  t.expect("MOTION");
  t.expect("Frames:");
  const int lf = t.line();
  const double frames = t.number("the frame count");
  if (frames < 0 || frames != std::floor(frames) || frames > 1e8) fail("{}: line {}: Frames: {} must be a whole number", name, lf, frames);
  t.expect("Frame");
  t.expect("Time:");
  const int lt = t.line();
  m.frame_time_s = t.number("the frame time");
  if (!(m.frame_time_s > 0)) fail("{}: line {}: Frame Time: {} s must be positive", name, lt, m.frame_time_s);
  const int channels = m.channel_count();
  const auto n = static_cast<Eigen::Index>(frames);
  // Every value must be present before allocating: frames x channels words remain.
  if (t.words.size() - t.at < static_cast<std::size_t>(n) * static_cast<std::size_t>(channels))
    fail("{}: {} frames of {} channels need {} values but {} follow 'Frame Time' (the file is truncated or Frames: is wrong)", name, n,
         channels, n * channels, t.words.size() - t.at);
  m.values.resize(n, channels);
  for (Eigen::Index k = 0; k < n; ++k) {
    const int line = t.line();
    for (int c = 0; c < channels; ++c) {
      m.values(k, c) = t.number("a channel value");
      if (c + 1 < channels && !t.done() && t.line() != line)
        fail("{}: line {}: frame {} has {} values; the hierarchy has {} channels", name, line, k + 1, c + 1, channels);
    }
  }
  if (!t.done()) fail("{}: line {}: '{}' after the last of the {} frames Frames: announced", name, t.line(), t.words[t.at], n);
  return m;
}

BvhMotion read_bvh(const std::string& path) { return read_bvh_text(read_input_file(path), path); }

std::string bvh_text(const BvhMotion& m) {
  std::string out = "HIERARCHY\n";
  std::vector<int> depth(m.joints.size(), 0);
  for (std::size_t i = 0; i < m.joints.size(); ++i) {
    const BvhJoint& j = m.joints[i];
    if (j.parent >= 0) depth[i] = depth[static_cast<std::size_t>(j.parent)] + 1;
    // Close the joints that end before this one.
    if (i > 0) {
      int d = depth[i - 1];
      while (d >= depth[i]) out += std::string(static_cast<std::size_t>(2 * d--), ' ') + "}\n";
    }
    const std::string indent(static_cast<std::size_t>(2 * depth[i]), ' ');
    out += indent + (j.parent < 0 ? "ROOT " + j.name : j.end_site ? std::string("End Site") : "JOINT " + j.name) + "\n";
    out += indent + "{\n";
    out += fmt::format("{}  OFFSET {} {} {}\n", indent, g10(j.offset.x()), g10(j.offset.y()), g10(j.offset.z()));
    if (!j.end_site) {
      out += fmt::format("{}  CHANNELS {}", indent, j.channels.size());
      for (const std::string& c : j.channels) out += " " + c;
      out += "\n";
    }
  }
  for (int d = m.joints.empty() ? -1 : depth.back(); d >= 0; --d) out += std::string(static_cast<std::size_t>(2 * d), ' ') + "}\n";
  out += fmt::format("MOTION\nFrames: {}\nFrame Time: {}\n", m.frames(), g10(m.frame_time_s));
  for (Eigen::Index k = 0; k < m.values.rows(); ++k) {
    for (Eigen::Index c = 0; c < m.values.cols(); ++c) out += (c ? " " : "") + g10(m.values(k, c));
    out += "\n";
  }
  return out;
}

void write_bvh(const std::string& path, const BvhMotion& motion) { write_text_file(path, bvh_text(motion)); }

Mat3 bvh_rotation(const std::vector<std::string>& channels, const double* values) {
  Mat3 R = Mat3::Identity();
  int k = 0;
  for (const std::string& c : channels) {
    if (c.size() < 2 || c.substr(1) != "rotation") {
      ++k;
      continue;
    }
    const int axis = c[0] - 'X';
    R = R * exp_so3(Vec3::Unit(axis) * values[k] * std::numbers::pi / 180.0);
    ++k;
  }
  return R;
}

}  // namespace hdm
