#pragma once
// The three error channels (STYLE.md, point 6):
//  - InputError: bad input (scene, mesh, path, parameter). Carries where and what to do; the command
//    line catches it, prints one line and exits non-zero.
//  - numerical outcomes (PPE not converged, time-step collapse) are reported in a run summary.
//  - SLOSH_CHECK: a broken invariant; prints both operands and aborts the run.
//  - OutputError: a run's output cannot be written (a full disk, a file-size limit): the run
//    stops early with its reason, as for a lost particle (exit 3), keeping what was written.
#include <fmt/format.h>
#include <stdexcept>
#include <string>

namespace slosh {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& message) : std::runtime_error(message) {}
};

class InvariantError : public std::logic_error {
 public:
  explicit InvariantError(const std::string& message) : std::logic_error(message) {}
};

}  // namespace slosh

#define SLOSH_CHECK_OP(a, op, b)                                                              \
  do {                                                                                        \
    const auto& slosh_a_ = (a);                                                               \
    const auto& slosh_b_ = (b);                                                               \
    if (!(slosh_a_ op slosh_b_))                                                              \
      throw ::slosh::InvariantError(fmt::format("{}:{}: check failed: {} {} {} ({} vs {})",   \
                                                __FILE__, __LINE__, #a, #op, #b, slosh_a_, slosh_b_)); \
  } while (0)
