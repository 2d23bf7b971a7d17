#pragma once
// Usage errors of both command lines in the format of every other error: one line,
// "<program>: error: <what> (see <program> --help)", exit status 2 (bad input is 1).
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "cli_validators.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice::cli {

/// Prints the usage error line; returns the exit status, 2.
inline int usage_error(std::string_view program, const std::string& message) {
  std::fprintf(stderr, "%.*s: error: %s (see %.*s --help)\n", static_cast<int>(program.size()), program.data(),
               printable(message, 400).c_str(), static_cast<int>(program.size()), program.data());
  return 2;
}

/// Parses the command line, every floating-point option checked finite. Returns nothing when the program should go on,
/// or the status to exit with: 0 after --help, 2 after a usage error (printed). `reword` may replace CLI11's message.
template <class Reword>
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, std::string_view program, Reword&& reword) {
  require_finite_numbers(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    return usage_error(program, reword(e));
  }
  return std::nullopt;
}

inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, std::string_view program) {
  return parse_command_line(app, argc, argv, program, [](const CLI::ParseError& e) { return std::string(e.what()); });
}

}  // namespace warpslice::cli
