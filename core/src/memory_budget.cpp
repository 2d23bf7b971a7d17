#include "warpslice/core/memory_budget.hpp"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {
std::atomic<std::uint64_t> g_budget{0};
}

std::uint64_t default_memory_budget() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return std::uint64_t{8} << 30;
  return static_cast<std::uint64_t>(pages) / 4 * 3 * static_cast<std::uint64_t>(page);
}

std::uint64_t memory_budget() {
  const std::uint64_t set = g_budget.load(std::memory_order_relaxed);
  return set != 0 ? set : default_memory_budget();
}

void set_memory_budget(std::uint64_t bytes) { g_budget.store(bytes, std::memory_order_relaxed); }

std::string human_bytes(double bytes) {
  static const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int unit = 0;
  while (bytes >= 1024.0 && unit < 6) bytes /= 1024.0, ++unit;
  return unit == 0 ? fmt::format("{:.0f} bytes", bytes) : fmt::format("{:.3g} {}", bytes, units[unit]);
}

void require_memory(double bytes, const std::string& what) {
  const auto budget = static_cast<double>(memory_budget());
  if (!(bytes <= budget))
    throw InputError(fmt::format("{} needs {}, above the memory budget of {} (raise it with --max-memory)", what,
                                 std::isfinite(bytes) ? human_bytes(bytes) : std::string("an unbounded amount"),
                                 human_bytes(budget)));
}

std::uint64_t parse_memory_size(const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  std::string unit = text.substr(used);
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = -1.0;
  if (unit.empty() || unit == "B")
    scale = 1.0;
  else if (unit == "K" || unit == "KB" || unit == "KIB")
    scale = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MIB")
    scale = 1024.0 * 1024.0;
  else if (unit == "G" || unit == "GB" || unit == "GIB")
    scale = 1024.0 * 1024.0 * 1024.0;
  else if (unit == "T" || unit == "TB" || unit == "TIB")
    scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  const double bytes = value * scale;
  if (used == 0 || scale < 0.0 || !(bytes >= 1.0) || bytes > 1.8e19)
    throw InputError(fmt::format("--max-memory: \"{}\" is not a memory size (e.g. 512M, 8G)", text));
  return static_cast<std::uint64_t>(bytes);
}

}  // namespace warpslice
