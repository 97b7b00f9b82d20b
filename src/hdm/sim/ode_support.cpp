#include "hdm/sim/ode_support.h"

#include <ode/ode.h>

#include <cstdarg>
#include <cstdio>
#include <mutex>

#include "hdm/core/error.h"

namespace hdm::ode {

namespace {

thread_local std::uint64_t t_messages = 0;
thread_local std::string t_last_message;
thread_local bool t_thread_ready = false;

std::string vformat(const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  return buf;
}

[[noreturn]] void on_error(int num, const char* msg, va_list ap) {
  throw Error("ODE error " + std::to_string(num) + ": " + vformat(msg, ap));
}

[[noreturn]] void on_debug(int num, const char* msg, va_list ap) {
  // An internal check fails when the state has gone non-finite or degenerate: the solver diverged.
  throw ConvergenceError("ODE internal check " + std::to_string(num) + " failed: " + vformat(msg, ap) +
              " (the simulation reached an invalid state; check the input for NaN or extreme values)");
}

void on_message(int /*num*/, const char* msg, va_list ap) {
  ++t_messages;
  t_last_message = vformat(msg, ap);
}

}  // namespace

void ensure_initialized() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetErrorHandler(on_error);
    dSetDebugHandler(on_debug);
    dSetMessageHandler(on_message);
  });
  if (!t_thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    t_thread_ready = true;
  }
}

std::uint64_t message_count() { return t_messages; }
std::string last_message() { return t_last_message; }

}  // namespace hdm::ode
