// POSIX fork, pipe and poll behind run_isolated (isolate.hpp).
#include "geometry/isolate.hpp"

#include "core/error.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>


namespace slosh::geometry {
namespace {

// What the child sends first: one byte saying how work() ended, then the length of what follows.
enum class Outcome : unsigned char { result = 0, input_error = 1, invariant_error = 2, out_of_memory = 3, other_error = 4 };

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// Address space the process has mapped now (bytes), from /proc/self/statm (first field, pages).
std::uint64_t mapped_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0;
  statm >> pages;
  return pages * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

// cap: the address-space limit (bytes), worked out by the parent before the fork, so that the
// child of a multithreaded process does no file reading or locale work of its own before work().
[[noreturn]] void child_main(int fd, const std::function<std::string()>& work, std::uint64_t cap) {
#if SLOSH_ISOLATION_CAPS_ADDRESS_SPACE
  // A fault in the reader ends the child at once: handlers the parent installed for its own faults
  // (a test framework's, say) are not the child's to run. Sanitizer builds keep theirs, which
  // print where the reader failed before the child exits.
  for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
  const rlimit address_space{cap, cap};
  ::setrlimit(RLIMIT_AS, &address_space);
#else
  (void)cap;
#endif
  Outcome outcome = Outcome::result;
  std::string body;
  try {
    body = work();
  } catch (const InputError& e) {
    outcome = Outcome::input_error;
    body = e.what();
  } catch (const InvariantError& e) {
    outcome = Outcome::invariant_error;
    body = e.what();
  } catch (const std::bad_alloc&) {
    outcome = Outcome::out_of_memory;
    body.clear();
  } catch (const std::exception& e) {
    outcome = Outcome::other_error;
    body = e.what();
  } catch (...) {
    outcome = Outcome::other_error;
    body = "an exception that is not a std::exception";
  }
  const std::uint64_t size = body.size();
  const bool sent = write_all(fd, &outcome, 1) && write_all(fd, &size, sizeof size) && write_all(fd, body.data(), body.size());
  // _exit: the parent's atexit handlers, stdio buffers and leak checks are the parent's.
  ::_exit(sent ? 0 : 1);
}

std::string describe_status(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = ::sigabbrev_np(sig);
    return fmt::format("stopped by signal SIG{} ({})", name != nullptr ? name : "?", ::strsignal(sig));
  }
  if (WIFEXITED(status)) return fmt::format("exited with status {} without a result", WEXITSTATUS(status));
  return "ended without a result";
}

}  // namespace

std::string run_isolated(const std::function<std::string()>& work, const IsolationLimits& limits) {
  // One day bounds any wait a caller means; past it the deadline's arithmetic would overflow.
  constexpr double kLongestWait = 86400.0;  // s
  if (!(limits.seconds > 0.0) || !std::isfinite(limits.seconds))
    throw InvariantError(fmt::format("run_isolated: limits.seconds must be a positive number, got {}", limits.seconds));
  const double seconds = std::min(limits.seconds, kLongestWait);
  const std::uint64_t mapped = mapped_bytes();
  const std::uint64_t cap = limits.extra_bytes > std::numeric_limits<std::uint64_t>::max() - mapped ? RLIM_INFINITY : mapped + limits.extra_bytes;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw IsolationError(IsolationError::Reason::no_child, fmt::format("cannot make a pipe for the reader ({})", std::strerror(errno)));
  // A 1 MiB pipe (Linux's default cap for unprivileged processes) instead of 64 KiB: a mesh of
  // millions of vertices then crosses in a few hundred writes rather than thousands.
  ::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw IsolationError(IsolationError::Reason::no_child, fmt::format("cannot start the reader process ({})", std::strerror(err)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], work, cap);
  }
  ::close(fds[1]);

  // Whatever ends the wait, a throw included (the reserve below can fail), the pipe is closed and
  // the child ended and reaped: no process is left writing into a pipe nobody reads.
  int status = 0;
  bool reaped = false;
  auto finish = [&](bool kill_child) {
    if (reaped) return;
    ::close(fds[0]);
    if (kill_child) ::kill(pid, SIGKILL);
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    reaped = true;
  };
  struct Guard {
    std::function<void()> on_exit;
    ~Guard() { on_exit(); }
  } guard{[&] { finish(true); }};

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  constexpr std::size_t kHeader = 1 + sizeof(std::uint64_t);
  std::string received;
  bool reserved = false;
  char chunk[1 << 16];
  bool timed_out = false, poll_failed = false;
  for (;;) {
    const auto now = Clock::now();
    if (now >= deadline) {
      timed_out = true;
      break;
    }
    // Rounded up: a wait rounded down would wake just before the deadline and end it early.
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now).count();
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1 << 30)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) {
      poll_failed = true;
      break;
    }
    if (ready == 0) continue;  // the deadline check above ends the wait
    const ssize_t n = ::read(fds[0], chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // end of file: the child has closed its end (sent all, or died)
    received.append(chunk, static_cast<std::size_t>(n));
    if (!reserved && received.size() >= kHeader) {
      // Room for the whole result at once: page faults are dear here (about 14 us per 4 KiB page
      // on this machine), and regrowing a string of hundreds of MB would touch it several times.
      std::uint64_t announced = 0;
      std::memcpy(&announced, received.data() + 1, sizeof announced);
      received.reserve(kHeader + static_cast<std::size_t>(std::min(announced, limits.extra_bytes)));
      reserved = true;
    }
  }
  finish(timed_out || poll_failed);
  if (timed_out) throw IsolationError(IsolationError::Reason::timed_out, fmt::format("did not finish within {:g} s", seconds));
  if (poll_failed) throw IsolationError(IsolationError::Reason::crashed, fmt::format("could not be waited for ({})", std::strerror(errno)));

  std::uint64_t size = 0;
  if (received.size() >= kHeader) std::memcpy(&size, received.data() + 1, sizeof size);
  const bool complete = received.size() >= kHeader && received.size() - kHeader == size && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!complete) {
    // A child stopped by the address-space cap often dies in a C allocation rather than a throw.
    throw IsolationError(IsolationError::Reason::crashed, describe_status(status));
  }
  const auto outcome = static_cast<Outcome>(received[0]);
  received.erase(0, kHeader);  // in place: no second copy of a result of hundreds of MB
  switch (outcome) {
    case Outcome::result: return received;
    case Outcome::input_error: throw InputError(received);
    case Outcome::invariant_error: throw InvariantError(received);
    case Outcome::out_of_memory:
      throw IsolationError(IsolationError::Reason::out_of_memory,
                           fmt::format("ran out of memory (allowed {:.1f} GiB more than slosh had)", static_cast<double>(limits.extra_bytes) / (1u << 30)));
    case Outcome::other_error: throw IsolationError(IsolationError::Reason::crashed, fmt::format("failed: {}", received));
  }
  throw IsolationError(IsolationError::Reason::crashed, "sent a result slosh cannot read");
}

}  // namespace slosh::geometry
