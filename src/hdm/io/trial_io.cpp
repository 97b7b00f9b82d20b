#include "hdm/io/trial_io.h"

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/c3d.h"
#include "hdm/io/csv.h"
#include "hdm/io/sto.h"
#include "hdm/io/trc.h"
#include "hdm/model/skeleton_markers.h"

namespace hdm {

bool is_trial_extension(const std::string& ext) {
  return ext == "c3d" || ext == "trc" || ext == "csv" || ext == "mot" || ext == "sto";
}

namespace {

Trial read_by_extension(const std::string& path, const ReadOptions& options) {
  const std::string ext = file_extension(path);
  if (ext == "c3d") return read_c3d(path, options);
  if (ext == "trc") return read_trc(path, options);
  if (ext == "csv") return read_csv(path, options);
  if (ext == "mot" || ext == "sto") return read_grf_trial(path, options);
  // Skeleton motions become virtual markers (model/skeleton_markers.h: the one read that needs the body model).
  if (ext == "amc") return read_amc_trial(path, options.skeleton, options.amc_rate_hz, options.up);
  if (ext == "bvh") return read_bvh_trial(path, options.up);
  fail(
      "{}: unknown extension '.{}'; hdm reads .c3d, .trc, .csv, ground reaction forces from .mot/.sto, and skeleton motions from .amc "
      "(with its .asf) and .bvh",
      path, ext);
}

void write_by_extension(const std::string& path, const Trial& trial, const WriteOptions& options) {
  const std::string ext = file_extension(path);
  if (ext == "c3d") {
    if (options.up == UpAxis::kY) fail("{}: hdm writes C3D z-up only (POINT:Y_SCREEN +Z); drop --out-up y", path);
    return write_c3d(path, trial);
  }
  if (ext == "trc") return write_trc(path, trial.markers, {options.up == UpAxis::kAuto ? UpAxis::kY : options.up, "mm"});
  if (ext == "csv") return write_csv(path, trial.markers, {options.up == UpAxis::kAuto ? UpAxis::kZ : options.up, "m"});
  if (ext == "mot" || ext == "sto") {
    if (trial.force_plates.empty()) fail("{}: the trial has no force plates to write as ground reaction forces", path);
    return write_sto(path, grf_table(trial.force_plates, options.up, options.grf_min_force_n));
  }
  fail("{}: unknown extension '.{}'; hdm writes .c3d, .trc, .csv, and force plates as ground reaction forces to .mot", path, ext);
}

}  // namespace

Trial read_trial(const std::string& path, const ReadOptions& options) {
  return rethrow_as<InputError>([&] { return read_by_extension(path, options); });
}

void write_trial(const std::string& path, const Trial& trial, const WriteOptions& options) {
  rethrow_as<InputError>([&] { write_by_extension(path, trial, options); });
}

}  // namespace hdm
