#pragma once
// Command-line value checks with messages a user can act on. CLI11's PositiveNumber reports "not
// in range 0.000000 to 1.79e308" written out in full (over 300 digits); these say what is wanted.
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace slosh::app {

// Whether text is wholly a finite number, and which.
inline bool finite_number(const std::string& text, double& x) {
  try {
    std::size_t used = 0;
    x = std::stod(text, &used);
    return used == text.size() && std::isfinite(x);
  } catch (const std::exception&) {
    return false;
  }
}

// A number greater than zero (an integer option takes only whole numbers: CLI11 checks that after).
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double x = 0.0;
        return finite_number(text, x) && x > 0.0 ? std::string() : "must be a number greater than 0, got '" + text + "'";
      },
      "> 0");
}

// A finite number (CLI::Range lets nan through: every comparison with it is false). Applied to each
// element of a list option.
inline CLI::Validator finite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double x = 0.0;
        return finite_number(text, x) ? std::string() : "must be a finite number, got '" + text + "'";
      },
      "finite");
}

// A file name that is not empty.
inline CLI::Validator non_empty() {
  return CLI::Validator([](std::string& text) -> std::string { return text.empty() ? "must name a file, got ''" : ""; }, "FILE");
}

}  // namespace slosh::app
