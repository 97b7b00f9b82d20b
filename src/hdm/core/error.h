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

// Throws hdm::Error with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace hdm
