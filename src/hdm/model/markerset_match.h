#pragma once
// Which marker set names a trial's markers: without --markerset, hdm scores the model's own markers
// and every built-in set against the trial's labels and picks the one that matches best, saying which.
// It refuses, naming the closest sets and the labels nothing matched, when none matches well.
#include <string>
#include <vector>

#include "hdm/model/model_spec.h"

namespace hdm {

struct MarkersetScore {
  std::string name;                 // built-in set name, or the model's (e.g. "the model's own markers")
  int matched = 0;                  // set markers found among the labels
  int size = 0;                     // markers in the set
  std::vector<std::string> absent;  // set markers not among the labels
  [[nodiscard]] double fraction() const { return size > 0 ? static_cast<double>(matched) / size : 0.0; }
};

// How many of `markers` are among `labels` (exact names, as pose fitting matches them).
MarkersetScore score_markerset(const std::vector<std::string>& labels, const std::vector<MarkerSpec>& markers, const std::string& name);

struct MarkersetChoice {
  bool builtin = false;              // false: the model's own markers are kept
  std::string name;                  // the chosen set
  std::vector<MarkerSpec> markers;   // its markers
  std::vector<JointCentreSpec> joint_centres;  // a built-in set's joint-centre rules (empty for the model's own)
  MarkersetScore score;
  std::vector<MarkersetScore> candidates;  // every set scored, best first
  std::vector<std::string> unused_labels;  // trial labels the chosen set does not name
  [[nodiscard]] std::string describe() const;  // "plug-in-gait (built-in): 39 of 39 markers in the trial"
};

// A set passes when at least `min_matched` of its markers, and at least `min_fraction` of them, are
// among the labels. The model's own markers are kept when they pass (a calibrated subject's markers
// carry its fitted offsets), else the best-matching built-in set is taken (ties: the larger match).
// Throws hdm::Error naming `trial` when no set passes: the closest sets with their scores and the
// trial labels that no set names.
MarkersetChoice choose_markerset(const std::vector<std::string>& labels, const std::vector<MarkerSpec>& own, const std::string& own_name,
                                 int min_matched, double min_fraction, const std::string& trial);

}  // namespace hdm
