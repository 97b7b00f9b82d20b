#pragma once
// Small synthetic trials shared by the io tests.
#include <cmath>

#include "hdm/io/force_plates.h"
#include "hdm/io/motion_data.h"

namespace hdm::test {

// Three markers (one gap), an analog channel, one type-2 plate and an event; `frames` at 100 Hz,
// analog and plate at 200 Hz. Positions are in metres with no particular precision.
inline Trial synthetic_trial(int frames = 5) {
  Trial t;
  t.markers.labels = {"LASI", "RASI", "LHEE"};
  t.markers.subject_prefix = "Subj:";
  t.markers.rate_hz = 100;
  t.markers.first_frame = 7;
  t.markers.resize(frames, 3, true);
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < 3; ++k) {
      if (f == 2 && k == 1) continue;
      t.markers.at(f, k) = Vec3(0.1 * k + 0.013 * f + 1.0 / 3.0, 0.25 + 0.001 * std::sin(f), 1.0 - 0.3 * k);
      t.markers.residuals[static_cast<std::size_t>(f * 3 + k)] = 0.0004 * (k + 1);
    }
  const int samples = 2 * frames;
  t.analog.labels = {"EMG1"};
  t.analog.units = {"V"};
  t.analog.descriptions = {"muscle"};
  t.analog.rate_hz = 200;
  t.analog.values.resize(samples, 1);
  for (int s = 0; s < samples; ++s) t.analog.values(s, 0) = 0.001 * s - 0.004;
  ForcePlate p;
  p.corners_W = {Vec3(0.6, 0.0, 0), Vec3(0.0, 0.0, 0), Vec3(0.0, 0.4, 0), Vec3(0.6, 0.4, 0)};  // plate z down
  p.origin_P = Vec3(0.001, -0.002, 0.04);
  set_plate_geometry(p);
  p.rate_hz = 200;
  std::vector<Vec3> F, M;
  for (int s = 0; s < samples; ++s) {
    F.emplace_back(3.0 + s, -2.0, -650.0 - 10 * s);  // plate z points down: the subject is pushed up
    M.emplace_back(15.0 - s, 25.0, 1.5);
  }
  set_plate_wrench(p, F, M);
  t.force_plates.push_back(p);
  t.events.push_back({"Foot Strike", "Left", 0.02, "heel down", "Subj", 1});
  return t;
}

}  // namespace hdm::test
