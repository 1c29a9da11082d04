#pragma once
// Command-line value checks with messages a user can act on. CLI11's PositiveNumber reports "not
// in range 0.000000 to 1.79e308" written out in full (over 300 digits); these say what is wanted.
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace slosh::app {

// A number greater than zero (an integer option takes only whole numbers: CLI11 checks that after).
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double x = std::stod(text, &used);
          if (used == text.size() && std::isfinite(x) && x > 0.0) return {};
        } catch (const std::exception&) {
        }
        return "must be a number greater than 0, got '" + text + "'";
      },
      "> 0");
}

// A finite number (CLI::Range lets nan through: every comparison with it is false). Applied to each
// element of a list option.
inline CLI::Validator finite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double x = std::stod(text, &used);
          if (used == text.size() && std::isfinite(x)) return {};
        } catch (const std::exception&) {
        }
        return "must be a finite number, got '" + text + "'";
      },
      "finite");
}

// A file name that is not empty.
inline CLI::Validator non_empty() {
  return CLI::Validator([](std::string& text) -> std::string { return text.empty() ? "must name a file, got ''" : ""; }, "FILE");
}

}  // namespace slosh::app
