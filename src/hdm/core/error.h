#pragma once
// Errors a user can cause (bad file, unknown marker, model that does not compile, diverging solver)
// are thrown as hdm::Error with a message that names the file, line, byte, marker or frame and says
// what would fix it. Internal invariants are asserts. Library code never exits the process.
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace hdm {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// The kinds a caller may want to tell apart (the Python module maps them to hdm.InputError,
// hdm.ModelError and hdm.ConvergenceError); every other user error is a plain Error.
// A file or data given to read, write or wrap that cannot be used (read_trial, write_trial).
class InputError : public Error {
 public:
  using Error::Error;
};
// A model or marker set that cannot be read or does not compile (read_model_file, BodyModel::compile,
// load_markerset).
class ModelError : public Error {
 public:
  using Error::Error;
};
// A solver that diverged (a non-finite state in the ODE world).
class ConvergenceError : public Error {
 public:
  using Error::Error;
};

// A run its caller stopped (a progress callback throws it, e.g. hdm view's cancel button). Not an
// Error: nothing was wrong with the input, and rethrow_as passes it through unchanged.
class Cancelled : public std::runtime_error {
 public:
  explicit Cancelled(const std::string& message = "cancelled") : std::runtime_error(message) {}
};

// Runs `body`; an Error it throws comes out as `Kind` with the same message (a Kind passes as it is).
template <typename Kind, typename Body>
auto rethrow_as(Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const Kind&) {
    throw;
  } catch (const Error& e) {
    throw Kind(e.what());
  }
}

// Throws hdm::Error with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace hdm
