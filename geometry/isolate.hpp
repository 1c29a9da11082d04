#pragma once
// Runs a reader of untrusted files in a child process, so that a hang, a crash or a runaway
// allocation inside a third-party reader becomes a clear error instead of taking slosh down.
//
// Why: assimp is our mesh importer and has hung, aborted and asked for gigabytes on malformed
// files (each found by tests/fuzz; mesh_import.cpp lists them). Those found are checked before
// assimp sees the file, but a CAD export can be damaged in ways nobody has fuzzed yet. The child
// is a fork of this process: it reads the file and sends back the result as bytes through a pipe;
// the parent waits at most IsolationLimits::seconds and the child may add at most
// IsolationLimits::extra_bytes of address space.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

// Whether the child's address space is capped: not in sanitizer builds, whose shadow memory takes
// terabytes of it. Tests of the cap read this.
#if defined(__SANITIZE_ADDRESS__)
#define SLOSH_ISOLATION_CAPS_ADDRESS_SPACE 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define SLOSH_ISOLATION_CAPS_ADDRESS_SPACE 0
#endif
#endif
#ifndef SLOSH_ISOLATION_CAPS_ADDRESS_SPACE
#define SLOSH_ISOLATION_CAPS_ADDRESS_SPACE 1
#endif

namespace slosh::geometry {

struct IsolationLimits {
  // Wall time (s) the child may take. Here the 18,432-triangle glass imports in 0.12-0.15 s and a
  // binary STL of 2 million unconnected triangles in 3 s, or 29 s with its vertices merged (what a
  // scene does); 120 s leaves room for CAD exports larger than any tank we mesh and still ends a
  // hang.
  double seconds = 120.0;
  // Address space (bytes) the child may add to what it inherits. assimp holds a mesh in about
  // 100 B per triangle and we copy it into doubles, so 8 GiB covers tens of millions of triangles;
  // the point is to stop a 300-byte file asking for 16 GB, not to police big meshes. Not applied
  // in sanitizer builds (SLOSH_ISOLATION_CAPS_ADDRESS_SPACE above).
  std::uint64_t extra_bytes = std::uint64_t{8} << 30;
};

// Why the child did not deliver a result.
class IsolationError : public std::runtime_error {
 public:
  enum class Reason { timed_out, out_of_memory, crashed, no_child };
  IsolationError(Reason reason, const std::string& what) : std::runtime_error(what), reason(reason) {}
  Reason reason;
};

// Runs work() in a forked child and returns the bytes it returned. An InputError or InvariantError
// thrown by work() is thrown again here with the same message. The child's death (a signal, an
// exit without a result, more time than limits.seconds) and std::bad_alloc in the child throw
// IsolationError. work() must not start OpenMP regions or threads: the child of a multithreaded
// process has only the forking thread.
std::string run_isolated(const std::function<std::string()>& work, const IsolationLimits& limits);

}  // namespace slosh::geometry
