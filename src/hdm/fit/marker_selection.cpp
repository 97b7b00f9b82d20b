#include "hdm/fit/marker_selection.h"

#include <algorithm>
#include <functional>
#include <set>

#include "hdm/core/error.h"

namespace hdm {

namespace {

struct Group {
  const char* name;
  std::function<bool(const std::string&)> has_segment;
};

bool starts(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
bool is_arm(const std::string& s) { return starts(s, "collar") || starts(s, "upper_arm") || starts(s, "forearm") || starts(s, "hand"); }
bool is_leg(const std::string& s) { return starts(s, "thigh") || starts(s, "shank") || starts(s, "heel") || starts(s, "toes"); }
bool is_torso(const std::string& s) { return s == "neck" || s == "upper_torso" || s == "lower_torso"; }

const std::vector<Group>& groups() {
  static const std::vector<Group> g{
      {"head", [](const std::string& s) { return s == "head"; }},
      {"neck", [](const std::string& s) { return s == "neck"; }},
      {"torso", is_torso},
      {"pelvis", [](const std::string& s) { return s == "pelvis"; }},
      {"trunk", [](const std::string& s) { return is_torso(s) || s == "pelvis"; }},
      {"arms", is_arm},
      {"hands", [](const std::string& s) { return starts(s, "hand"); }},
      {"legs", is_leg},
      {"feet", [](const std::string& s) { return starts(s, "heel") || starts(s, "toes"); }},
      {"right", [](const std::string& s) { return s.ends_with("_r"); }},
      {"left", [](const std::string& s) { return s.ends_with("_l"); }},
      {"all", [](const std::string&) { return true; }},
  };
  return g;
}

}  // namespace

std::vector<std::string> marker_group_names() {
  std::vector<std::string> out;
  for (const auto& g : groups()) out.emplace_back(g.name);
  return out;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    const auto b = cur.find_first_not_of(" \t");
    const auto e = cur.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(cur.substr(b, e - b + 1));
    cur.clear();
  };
  for (char c : text) {
    if (c == ',') flush();
    else cur += c;
  }
  flush();
  return out;
}

std::vector<int> select_markers(const BodyModel& model, const std::vector<std::string>& items) {
  std::set<int> chosen;
  for (const std::string& raw : items) {
    for (const std::string& item : split_list(raw)) {
      if (auto m = model.find_marker(item)) {
        chosen.insert(*m);
        continue;
      }
      const auto g = std::find_if(groups().begin(), groups().end(), [&](const Group& gr) { return item == gr.name; });
      if (g == groups().end()) {
        std::string names;
        for (const auto& mk : model.markers()) names += (names.empty() ? "" : " ") + mk.name;
        std::string group_names;
        for (const auto& n : marker_group_names()) group_names += (group_names.empty() ? "" : ", ") + n;
        fail("--markers: '{}' is neither a marker of model '{}' nor a group (groups: {}; markers: {})", item, model.name(), group_names, names);
      }
      int matched = 0;
      for (std::size_t i = 0; i < model.markers().size(); ++i) {
        const auto& seg = model.segments()[static_cast<std::size_t>(model.markers()[i].segment)].name;
        if (g->has_segment(seg)) {
          chosen.insert(static_cast<int>(i));
          ++matched;
        }
      }
      if (matched == 0)
        fail("--markers: group '{}' selects no marker of model '{}' (its segments carry none)", item, model.name());
    }
  }
  return {chosen.begin(), chosen.end()};
}

}  // namespace hdm
