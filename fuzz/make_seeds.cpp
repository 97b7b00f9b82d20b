// Writes a small seed corpus for the fuzzers: C3D files in every processor format (Intel, DEC,
// SGI/MIPS) and storage (float, integer) with markers, gaps, analog channels, a force plate and
// events, and TRC files in the flavours the reader must handle.
//   fuzz_make_seeds <c3d-corpus-dir> <trc-corpus-dir>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

#include "hdm/core/file_util.h"
#include "hdm/io/c3d.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/trc.h"

namespace {

hdm::Trial seed_trial() {
  hdm::Trial t;
  t.markers.labels = {"LASI", "RASI", "LHEE"};
  t.markers.subject_prefix = "Seed:";
  t.markers.rate_hz = 100;
  t.markers.first_frame = 3;
  t.markers.resize(4, 3, true);
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 3; ++k) {
      if (f == 2 && k == 1) continue;  // a gap
      t.markers.at(f, k) = hdm::Vec3(0.1 * k + 0.01 * f, 0.2, 1.0 - 0.3 * k);
      t.markers.residuals[static_cast<std::size_t>(f * 3 + k)] = 0.0005;
    }
  t.analog.labels = {"EMG1"};
  t.analog.units = {"V"};
  t.analog.descriptions = {""};
  t.analog.rate_hz = 200;
  t.analog.values = Eigen::MatrixXd::Constant(8, 1, 0.25);
  hdm::ForcePlate p;
  p.corners_W = {hdm::Vec3(0.5, 0.5, 0), hdm::Vec3(-0.5, 0.5, 0), hdm::Vec3(-0.5, -0.5, 0), hdm::Vec3(0.5, -0.5, 0)};
  hdm::set_plate_geometry(p);
  p.rate_hz = 200;
  std::vector<hdm::Vec3> F(8, hdm::Vec3(5, -3, 700)), M(8, hdm::Vec3(10, 20, 1));
  hdm::set_plate_wrench(p, F, M);
  t.force_plates.push_back(p);
  t.events.push_back({"Foot Strike", "Left", 0.01, "", "Seed", 1});
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_make_seeds <c3d-corpus-dir> <trc-corpus-dir>\n";
    return 2;
  }
  std::filesystem::create_directories(argv[1]);
  std::filesystem::create_directories(argv[2]);
  const hdm::Trial t = seed_trial();
  for (int proc : {84, 85, 86})
    for (bool integer : {false, true}) {
      const auto b = hdm::c3d_bytes(t, {proc, integer});
      hdm::write_text_file(fmt::format("{}/seed-{}-{}.c3d", argv[1], proc, integer ? "int" : "float"),
                           std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
    }
  const std::string trc = hdm::trc_text(t.markers, "seed.trc");
  hdm::write_text_file(std::string(argv[2]) + "/seed-opensim.trc", trc);
  std::string crlf;
  for (char c : trc) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  hdm::write_text_file(std::string(argv[2]) + "/seed-crlf.trc", crlf);
  hdm::write_text_file(
      std::string(argv[2]) + "/seed-blanks.trc",
      "PathFileType\t4\t(X/Y/Z)\tb.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
      "OrigNumFrames\n100\t100\t9\t66\tmm\t100\t1\t3\nFrame#\tTime\tR.Knee one\t\t\tL.Knee\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n"
      "1\t0.00\t\t\t\t1.5E+02\t-2.0e1\t  NaN\n2\t0.01\t1\t2\t3\tnan\tNAN\t-nan(ind)\t7\t8\t9\n3\t0.02\t1\t2\t3\n");
  std::cout << "seeds written to " << argv[1] << " and " << argv[2] << "\n";
  return 0;
}
