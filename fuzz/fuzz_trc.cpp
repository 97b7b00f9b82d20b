// libFuzzer target: the TRC reader on arbitrary text, then the writer and reader again on whatever it
// accepted. hdm::Error is the expected answer to bad input; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hdm/core/error.h"
#include "hdm/io/trc.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  hdm::Trial trial;
  try {
    trial = hdm::read_trc_text(text, "fuzz.trc");
  } catch (const hdm::Error&) {
    return 0;
  }
  try {
    const std::string again = hdm::trc_text(trial.markers, "fuzz.trc");
    (void)hdm::read_trc_text(again, "fuzz-rewritten.trc");
  } catch (const hdm::Error&) {
  }
  return 0;
}
