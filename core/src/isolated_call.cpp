#include "warpslice/core/isolated_call.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define WARPSLICE_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define WARPSLICE_ADDRESS_SANITIZER 1
#endif
#endif

namespace warpslice {
namespace {

void write_all(int fd, const char* data, std::size_t bytes) {
  while (bytes > 0) {
    const ssize_t n = ::write(fd, data, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(3);
    data += n, bytes -= static_cast<std::size_t>(n);
  }
}

// The child answers with one status byte ('+' a result, '-' an error message) and the bytes.
[[noreturn]] void run_child(const std::function<std::string()>& work, int fd, double address_bytes) {
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) ::dup2(null, STDOUT_FILENO), ::dup2(null, STDERR_FILENO);
#ifndef WARPSLICE_ADDRESS_SANITIZER
  if (address_bytes > 0.0) {
    const rlimit limit{static_cast<rlim_t>(address_bytes), static_cast<rlim_t>(address_bytes)};
    ::setrlimit(RLIMIT_AS, &limit);
  }
#else
  (void)address_bytes;
#endif
  std::string answer;
  try {
    answer = "+" + work();
  } catch (const std::bad_alloc&) {
    answer = "-ran out of memory";
  } catch (const std::exception& e) {
    answer = std::string("-") + e.what();
  } catch (...) {
    answer = "-failed";
  }
  write_all(fd, answer.data(), answer.size());
  ::_exit(0);
}

}  // namespace

std::string call_isolated(const std::function<std::string()>& work, const std::string& what,
                          const IsolationLimits& limits) {
  int fds[2];
  if (::pipe(fds) != 0) throw IoError(fmt::format("{}: cannot create a pipe: {}", what, std::strerror(errno)));
  const double address_bytes =
      limits.bytes > 0.0 ? limits.bytes : static_cast<double>(memory_budget()) + double(std::uint64_t{1} << 30);
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]), ::close(fds[1]);
    throw IoError(fmt::format("{}: cannot start a reader process: {}", what, std::strerror(errno)));
  }
  if (child == 0) {
    ::close(fds[0]);
    run_child(work, fds[1], address_bytes);
  }
  ::close(fds[1]);
  std::string answer;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limits.seconds);
  char buffer[65536];
  for (;;) {
    const auto left = std::chrono::duration<double, std::milli>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0.0) {
      timed_out = true;
      break;
    }
    pollfd ready{fds[0], POLLIN, 0};
    const int n = ::poll(&ready, 1, static_cast<int>(std::min(left, 1000.0)) + 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) continue;
    const ssize_t got = ::read(fds[0], buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) throw InputError(fmt::format("{}: the reader did not finish within {:.0f} s", what, limits.seconds));
  if (WIFSIGNALED(status))
    throw InputError(fmt::format("{}: the reader crashed on it (signal {}: {})", what, WTERMSIG(status),
                                 strsignal(WTERMSIG(status))));
  if (answer.empty()) throw InputError(fmt::format("{}: the reader stopped without an answer (exit status {})", what,
                                                   WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  if (answer[0] == '-') throw InputError(fmt::format("{}: {}", what, answer.substr(1)));
  return answer.substr(1);
}

}  // namespace warpslice
