#pragma once
// Process-wide ODE set-up: one-time initialisation, per-thread data, and handlers that turn ODE's
// errors into hdm::Error (instead of abort) and count its solver messages.
#include <cstdint>
#include <string>

namespace hdm::ode {

// Initialises ODE once per process and allocates ODE's per-thread data for the calling thread.
// Safe to call from any thread, any number of times.
void ensure_initialized();

// Number of ODE solver messages ("LCP internal error" and the like) seen on this thread so far, and
// the last one's text.
std::uint64_t message_count();
std::string last_message();

}  // namespace hdm::ode
