#include "warpslice/io/plane_file.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice {
namespace {

using nlohmann::json;

std::vector<double> number_array(const json& j, const char* key, std::size_t size, const std::string& source) {
  if (!j.contains(key)) throw InputError(fmt::format("{}: \"{}\" is missing", source, key));
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != size)
    throw InputError(fmt::format("{}: \"{}\" must be an array of {} numbers", source, key, size));
  std::vector<double> v;
  for (const json& x : a) {
    if (!x.is_number())
      throw InputError(fmt::format("{}: \"{}\" must hold numbers only, found {}", source, key, x.dump()));
    v.push_back(x.get<double>());
  }
  return v;
}

}  // namespace

ImagePlane parse_plane_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number too large
    throw InputError(fmt::format("{}: not valid JSON: {}", source, e.what()));
  }
  if (!j.is_object()) throw InputError(fmt::format("{}: expected a JSON object", source));
  for (const auto& [key, value] : j.items())
    if (key != "origin" && key != "u" && key != "v" && key != "spacing" && key != "size")
      throw InputError(fmt::format("{}: unknown key \"{}\" (expected origin, u, v, spacing, size)", source, key));
  ImagePlane p;
  const auto o = number_array(j, "origin", 3, source), u = number_array(j, "u", 3, source),
             v = number_array(j, "v", 3, source), s = number_array(j, "spacing", 2, source),
             n = number_array(j, "size", 2, source);
  p.origin = {o[0], o[1], o[2]};
  p.u = {u[0], u[1], u[2]};
  p.v = {v[0], v[1], v[2]};
  p.spacing = {s[0], s[1]};
  for (int k = 0; k < 2; ++k) {
    if (n[k] != std::floor(n[k]) || n[k] < 1 || n[k] > 1e9)
      throw InputError(fmt::format("{}: \"size\" must hold two positive integers, got [{}, {}]", source, n[0], n[1]));
    p.size[k] = static_cast<std::int64_t>(n[k]);
  }
  p.validate(source);
  return p;
}

ImagePlane read_plane_file(const std::filesystem::path& path) {
  return parse_plane_json(read_file(path), path.string());
}

std::string plane_to_json(const ImagePlane& p) {
  json j = {{"origin", {p.origin.x(), p.origin.y(), p.origin.z()}},
            {"u", {p.u.x(), p.u.y(), p.u.z()}},
            {"v", {p.v.x(), p.v.y(), p.v.z()}},
            {"spacing", {p.spacing[0], p.spacing[1]}},
            {"size", {p.size[0], p.size[1]}}};
  return j.dump(2) + "\n";
}

}  // namespace warpslice
