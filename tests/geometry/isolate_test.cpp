// run_isolated: what comes back from the reader process, and how each way of failing is reported.
#include "core/error.hpp"
#include "geometry/isolate.hpp"
#include "geometry/mesh.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <new>
#include <vector>

using namespace slosh::geometry;

namespace {

IsolationLimits quick(double seconds) {
  IsolationLimits l;
  l.seconds = seconds;
  return l;
}

IsolationError::Reason failure_of(const std::function<std::string()>& work, const IsolationLimits& limits) {
  try {
    run_isolated(work, limits);
  } catch (const IsolationError& e) {
    return e.reason;
  }
  FAIL("run_isolated returned a result where the child should have failed");
  return IsolationError::Reason::no_child;
}

}  // namespace

TEST_CASE("run_isolated returns the child's bytes, larger ones than a pipe holds too", "[isolate]") {
  CHECK(run_isolated([] { return std::string("walls"); }, {}) == "walls");
  CHECK(run_isolated([] { return std::string(); }, {}).empty());
  // 8 MiB with every byte value: far past the 64 KiB a pipe buffers, so both ends must keep going.
  std::string big(8u << 20, '\0');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 2654435761u >> 13);
  CHECK(run_isolated([&] { return big; }, {}) == big);
}

TEST_CASE("run_isolated passes the child's input and invariant errors on with their messages", "[isolate]") {
  CHECK_THROWS_MATCHES(run_isolated([]() -> std::string { throw slosh::InputError("tank.stl: no triangles"); }, {}), slosh::InputError,
                       Catch::Message("tank.stl: no triangles"));
  CHECK_THROWS_MATCHES(run_isolated([]() -> std::string { throw slosh::InvariantError("check failed"); }, {}), slosh::InvariantError,
                       Catch::Message("check failed"));
}

TEST_CASE("run_isolated ends a child that hangs, crashes or exits without a result", "[isolate]") {
  const auto start = std::chrono::steady_clock::now();
  CHECK(failure_of([]() -> std::string { for (;;) ::pause(); }, quick(0.3)) == IsolationError::Reason::timed_out);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(waited >= 0.3);
  CHECK(waited < 5.0);  // the kill is immediate; 5 s only allows for a loaded machine

  CHECK(failure_of([]() -> std::string { std::abort(); }, {}) == IsolationError::Reason::crashed);
  CHECK_THROWS_WITH(run_isolated([]() -> std::string { std::abort(); }, {}), Catch::Contains("SIGABRT"));
  CHECK(failure_of([]() -> std::string { ::_exit(3); }, {}) == IsolationError::Reason::crashed);
}

#if SLOSH_ISOLATION_CAPS_ADDRESS_SPACE
TEST_CASE("run_isolated holds the child to its address-space allowance", "[isolate]") {
  IsolationLimits l;
  l.extra_bytes = std::uint64_t{256} << 20;  // 256 MiB more than the test binary has mapped
  const auto greedy = []() -> std::string {
    std::vector<char> v(std::size_t{4} << 30, 1);  // 4 GiB, touched
    return std::string(1, v.back());
  };
  CHECK(failure_of(greedy, l) == IsolationError::Reason::out_of_memory);
}
#endif

TEST_CASE("run_isolated refuses a nonsense time limit", "[isolate]") {
  CHECK_THROWS_AS(run_isolated([] { return std::string(); }, quick(0.0)), slosh::InvariantError);
  CHECK_THROWS_AS(run_isolated([] { return std::string(); }, quick(-1.0)), slosh::InvariantError);
}

TEST_CASE("a PLY file assimp never finishes reading is an input error after the time limit", "[isolate][mesh_check]") {
  // A \r at the start of the end_header line: assimp's line reader skips from a line-end byte to
  // the next \n, so it never sees end_header and loops at the end of the file (assimp 5.2.5). The
  // check before assimp reads the line as end_header, so only the reader process's limit stops it.
  const std::string path = slosh::test::write_temp("hang.ply", "ply\nformat ascii 1.0\nelement vertex 0\n\rend_header\n");
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(load_mesh(path, 1.0, true, quick(1.0)), Catch::Contains("hang.ply") && Catch::Contains("did not finish within 1 s"));
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 10.0);
}

TEST_CASE("a PLY file whose magic is in another case is checked like any PLY", "[mesh_check]") {
  // Found by tests/fuzz: assimp reads "plY" as PLY, and the header without end_header hung it.
  const std::string path = slosh::test::write_temp("case.ply", "plY\nformat ascii 1.0\nelement vertex 3\nproperty float x\n0\n1\n2\n");
  // A short limit: were the check to let the file through, assimp would hang until it.
  CHECK_THROWS_WITH(load_mesh(path, 1.0, true, quick(5.0)), Catch::Contains("case.ply") && Catch::Contains("no end_header"));
  const std::string leading = slosh::test::write_temp("leading.ply", "\nPLY\nformat ascii 1.0\nelement vertex 3\nproperty float x\n0\n1\n2\n");
  CHECK_THROWS_WITH(load_mesh(leading, 1.0, true, quick(5.0)), Catch::Contains("no end_header"));
}
