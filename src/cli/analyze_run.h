#pragma once
// hdm analyze's options and its run, shared with hdm view TRIAL (which analyses a trial, then shows it).
#include <string>

#include "cli/common.h"
#include "hdm/pipeline/analysis.h"

namespace hdm::cli {

struct AnalyzeRun {
  std::string trial;
  std::string static_trial;
  std::string out = "analysis";
  std::string grf;
  std::string compare_grf;
  bool force_plates = false;
  std::string support = "distributed";
  AnalysisOptions analysis;
  ModelOptions model;
  ParamOptions params;
  TrialOptions trial_options;
  std::string solver = "dense";
  bool json = false;
  bool accept_poor = false;
};

// Reads the trial, runs the analysis and writes the folder, as hdm analyze does; throws hdm::Error.
void run_analyze(AnalyzeRun& options);

}  // namespace hdm::cli
