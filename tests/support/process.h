#pragma once
// The hdm executable started in the background, for the tests that interrupt or kill it.
#include <sys/types.h>

#include <string>
#include <vector>

namespace hdm::test {

// Starts hdm with `args`, its output thrown away; returns its pid.
pid_t spawn_hdm(const std::vector<std::string>& args);
// Waits for `pid` and returns its waitpid status.
int wait_status(pid_t pid);

}  // namespace hdm::test
