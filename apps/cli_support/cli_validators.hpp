#pragma once
// Option checks whose failures read like the rest of warpslice's errors ("--interp: must be one of
// nearest, linear, cubic; got \"bicubic\""), instead of CLI11's set syntax.
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "warpslice/core/error.hpp"
#include "warpslice/core/named_values.hpp"
#include "warpslice/core/number_token.hpp"

namespace warpslice::cli {

inline std::string joined(const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return list;
}

/// The value must be one of `names` (case-sensitive, as the docs spell them).
inline CLI::Validator one_of(std::vector<std::string> names) {
  const std::string list = joined(names);
  return CLI::Validator(
      [names = std::move(names), list](std::string& value) -> std::string {
        for (const auto& n : names)
          if (value == n) return {};
        return "must be one of " + list + "; got \"" + printable(value) + "\"";
      },
      "{" + list + "}");
}

/// Maps a name (any case) to an enumerator, for enum options.
template <class Enum>
CLI::Validator named(std::map<std::string, Enum> values) {
  std::vector<std::string> names;
  for (const auto& [name, v] : values) names.push_back(name);
  const std::string list = joined(names);
  return CLI::Validator(
      [values = std::move(values), list](std::string& value) -> std::string {
        std::string lower = value;
        for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        const auto it = values.find(lower);
        if (it == values.end()) return "must be one of " + list + "; got \"" + printable(value) + "\"";
        value = std::to_string(static_cast<long long>(it->second));
        return {};
      },
      "{" + list + "}");
}

/// Maps a name (any case) from one of the library's name tables to its enumerator.
template <class Enum, std::size_t N>
CLI::Validator named(const std::array<NamedValue<Enum>, N>& table) {
  std::map<std::string, Enum> values;
  for (const NamedValue<Enum>& entry : table) values.emplace(entry.name, entry.value);
  return named(std::move(values));
}

/// The value must be one of the names in one of the library's name tables.
template <class Enum, std::size_t N>
CLI::Validator one_of(const std::array<NamedValue<Enum>, N>& table) {
  return one_of(names_of(table));
}

/// An integer in [lo, hi], written as one ("1.5", "1e3" and "-0x10" are refused).
inline CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& value) -> std::string {
        std::size_t used = 0;
        long long v = 0;
        try {
          v = std::stoll(value, &used, 10);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != value.size() || v < lo || v > hi)
          return "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + "; got \"" +
                 printable(value) + "\"";
        return {};
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

/// The whole of `value` as a number (number_token's rule); NaN when it is none ("1.5x", "", "-").
inline double whole_number(const std::string& value) { return number_token(value).value_or(std::nan("")); }

/// A finite number > 0.
inline CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        const double v = whole_number(value);
        if (!(v > 0.0) || !std::isfinite(v)) return "must be a finite number > 0; got \"" + printable(value) + "\"";
        return {};
      },
      "NUMBER > 0");
}

/// A number in [lo, hi] (`unit` follows it in the message, e.g. " mm").
inline CLI::Validator number_in(double lo, double hi, std::string unit = "") {
  const std::string range = fmt::format("[{:g}, {:g}]{}", lo, hi, unit);
  return CLI::Validator(
      [lo, hi, range](std::string& value) -> std::string {
        const double v = whole_number(value);
        if (!(v >= lo && v <= hi)) return "must be a number in " + range + "; got \"" + printable(value) + "\"";
        return {};
      },
      "NUMBER in " + range);
}

/// A finite number: what every floating-point option needs ("inf" and "nan" parse as doubles).
inline CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        if (!std::isfinite(whole_number(value))) return "must be a finite number; got \"" + printable(value) + "\"";
        return {};
      },
      "");
}

/// Gives every floating-point option of `app` and its subcommands the finite_number check, so
/// that "--box inf 10 10" is refused under the option's name, not later as a non-finite node.
inline void require_finite_numbers(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    // "FLOAT", or "[FLOAT,FLOAT,FLOAT]" for a tuple; validators' descriptions follow a ':'.
    const std::string type = option->get_type_name();
    if (type.substr(0, type.find(':')).find("FLOAT") != std::string::npos) option->check(finite_number());
  }
  for (CLI::App* sub : app.get_subcommands({})) require_finite_numbers(*sub);
}

}  // namespace warpslice::cli
