// Internal to the CLI: what its commands share (main.cpp dispatches; a command with much of its
// own, like animate, has its own file).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace volart::cli {

// A command line that does not parse: main prints it with the usage.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

int Animate(const std::vector<std::string>& args);

}  // namespace volart::cli
