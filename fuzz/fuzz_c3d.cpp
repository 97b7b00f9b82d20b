// libFuzzer target: the C3D reader on arbitrary bytes, then the writer and reader again on whatever
// it accepted. hdm::Error is the expected answer to bad input; any other exception, crash, leak,
// sanitizer report or timeout is a bug.
#include <cstddef>
#include <cstdint>
#include <span>

#include "hdm/core/error.h"
#include "hdm/io/c3d.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hdm::Trial trial;
  try {
    trial = hdm::read_c3d_bytes(std::span(data, size), "fuzz.c3d");
  } catch (const hdm::Error&) {
    return 0;
  }
  try {
    const std::vector<std::uint8_t> again = hdm::c3d_bytes(trial);
    (void)hdm::read_c3d_bytes(again, "fuzz-rewritten.c3d");
  } catch (const hdm::Error&) {
  }
  return 0;
}
