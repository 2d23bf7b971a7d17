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
#include <fstream>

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
    answer = work();
    answer.insert(answer.begin(), '+');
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

// The parent's side of the child: however the parent leaves (an answer, an error, an exception
// while reading), the pipe is closed and the child killed and reaped.
class ChildProcess {
 public:
  ChildProcess(pid_t pid, int fd) : m_pid(pid), m_fd(fd) {}
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    if (m_fd >= 0) ::close(m_fd);
    if (m_pid > 0) {
      ::kill(m_pid, SIGKILL);
      reap();
    }
  }
  int fd() const { return m_fd; }
  /// Closes the pipe, kills the child if asked, and returns its wait status.
  int finish(bool kill) {
    ::close(m_fd);
    m_fd = -1;
    if (kill) ::kill(m_pid, SIGKILL);
    const int status = reap();
    m_pid = -1;
    return status;
  }

 private:
  int reap() const {
    int status = 0;
    while (::waitpid(m_pid, &status, 0) < 0 && errno == EINTR) {
    }
    return status;
  }
  pid_t m_pid;
  int m_fd;
};

// The address space the process already has: the child inherits it, so its bound is this plus
// what it may add.
double address_space_bytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0.0;
  statm >> pages;
  return pages * static_cast<double>(::sysconf(_SC_PAGE_SIZE));
}

}  // namespace

std::string call_isolated(const std::function<std::string()>& work, const std::string& what,
                          const IsolationLimits& limits) {
  int fds[2];
  // Close-on-exec: a program another thread starts must not hold the pipe open.
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw IoError(fmt::format("{}: cannot create a pipe: {}", what, std::strerror(errno)));
  const double address_bytes =
      address_space_bytes() + (limits.bytes > 0.0 ? limits.bytes : static_cast<double>(memory_budget()));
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
  ChildProcess process(child, fds[0]);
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
    pollfd ready{process.fd(), POLLIN, 0};
    const int n = ::poll(&ready, 1, static_cast<int>(std::min(left, 1000.0)) + 1);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw IoError(fmt::format("{}: waiting for the reader failed: {}", what, std::strerror(errno)));
    if (n == 0) continue;
    const ssize_t got = ::read(process.fd(), buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(got));
    if (static_cast<double>(answer.size()) > static_cast<double>(memory_budget()))
      throw InputError(fmt::format("{}: the reader's answer exceeds the memory budget of {}", what,
                                   human_bytes(static_cast<double>(memory_budget()))));
  }
  const int status = process.finish(timed_out);
  if (timed_out) throw InputError(fmt::format("{}: the reader did not finish within {:.0f} s", what, limits.seconds));
  if (WIFSIGNALED(status))
    throw InputError(fmt::format("{}: the reader crashed on it (signal {}: {})", what, WTERMSIG(status),
                                 strsignal(WTERMSIG(status))));
  if (answer.empty())
    throw InputError(fmt::format("{}: the reader stopped without an answer (exit status {})", what,
                                 WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  if (answer[0] == '-') throw InputError(fmt::format("{}: {}", what, answer.substr(1)));
  answer.erase(0, 1);
  return answer;
}

}  // namespace warpslice
