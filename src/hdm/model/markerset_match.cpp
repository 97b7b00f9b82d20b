#include "hdm/model/markerset_match.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "hdm/core/error.h"
#include "hdm/model/model_file.h"

namespace hdm {

MarkersetScore score_markerset(const std::vector<std::string>& labels, const std::vector<MarkerSpec>& markers, const std::string& name) {
  const std::set<std::string> have(labels.begin(), labels.end());
  MarkersetScore s;
  s.name = name;
  s.size = static_cast<int>(markers.size());
  for (const MarkerSpec& m : markers) {
    if (have.count(m.name))
      ++s.matched;
    else
      s.absent.push_back(m.name);
  }
  return s;
}

std::string MarkersetChoice::describe() const {
  return fmt::format("{}{}: {} of its {} markers are in the trial", name, builtin ? " (built-in marker set)" : "", score.matched, score.size);
}

namespace {

bool passes(const MarkersetScore& s, int min_matched, double min_fraction) {
  return s.matched >= min_matched && s.matched >= std::ceil(min_fraction * s.size - 1e-9);
}

std::string joined(const std::vector<std::string>& names, std::size_t most) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < most; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > most) out += fmt::format(" and {} more", names.size() - most);
  return out;
}

}  // namespace

MarkersetChoice choose_markerset(const std::vector<std::string>& labels, const std::vector<MarkerSpec>& own, const std::string& own_name,
                                 int min_matched, double min_fraction, const std::string& trial) {
  MarkersetChoice choice;
  std::vector<std::pair<MarkersetScore, std::vector<MarkerSpec>>> scored;
  std::vector<std::vector<JointCentreSpec>> centres;  // per entry of `scored`
  if (!own.empty()) {
    scored.emplace_back(score_markerset(labels, own, own_name), own);
    centres.emplace_back();
  }
  for (const std::string& name : builtin_markersets()) {
    MarkerSet set = load_markerset(name);
    scored.emplace_back(score_markerset(labels, set.markers, name), std::move(set.markers));
    centres.push_back(std::move(set.joint_centres));
  }
  // Every set in order of how well it names the labels (ties: the larger match); the model's own
  // markers keep their place at 0 in `scored`.
  std::vector<std::size_t> order(scored.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const MarkersetScore& x = scored[a].first;
    const MarkersetScore& y = scored[b].first;
    return x.fraction() != y.fraction() ? x.fraction() > y.fraction() : x.matched > y.matched;
  });
  for (std::size_t i : order) choice.candidates.push_back(scored[i].first);

  const auto take = [&](std::size_t i, bool builtin) {
    choice.builtin = builtin;
    choice.name = scored[i].first.name;
    choice.score = scored[i].first;
    choice.markers = scored[i].second;
    choice.joint_centres = centres[i];
    std::set<std::string> named;
    for (const MarkerSpec& m : choice.markers) named.insert(m.name);
    for (const std::string& l : labels)
      if (!named.count(l)) choice.unused_labels.push_back(l);
    return choice;
  };
  if (!own.empty() && passes(scored[0].first, min_matched, min_fraction)) return take(0, false);
  // The best built-in set that passes (the model's own markers lost already, or there are none).
  const std::size_t own_index = own.empty() ? scored.size() : 0;
  std::size_t best = scored.size();
  for (std::size_t i : order)
    if (i != own_index && passes(scored[i].first, min_matched, min_fraction)) {
      best = i;
      break;
    }
  if (best < scored.size()) return take(best, true);

  std::string closest;
  for (std::size_t i = 0; i < choice.candidates.size() && i < 3; ++i) {
    const MarkersetScore& s = choice.candidates[i];
    closest += fmt::format("{}{} ({} of {})", i ? ", " : "", s.name, s.matched, s.size);
  }
  std::set<std::string> any;
  for (const auto& [s, markers] : scored)
    for (const MarkerSpec& m : markers) any.insert(m.name);
  std::vector<std::string> unnamed;
  for (const std::string& l : labels)
    if (!any.count(l)) unnamed.push_back(l);
  fail("{}: no marker set names this trial's markers well enough (need {} markers and {:.0f}% of the set): the closest are {}; "
       "labels no set names: {}. Write a marker set for these labels (the hdm-markerset TOML of docs/model-format.md) "
       "and pass it with --markerset FILE",
       trial, min_matched, 100.0 * min_fraction, closest, unnamed.empty() ? std::string("none") : joined(unnamed, 12));
}

}  // namespace hdm
