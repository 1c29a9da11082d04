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

}  // namespace slosh::app
