#include "warpslice/modalities/probe_file.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice {
namespace {

using nlohmann::json;

double number(const json& j, const char* key, const std::string& source) {
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw InputError(fmt::format("{}: \"{}\" must be a finite number, found {}", source, key, v.dump()));
  return v.get<double>();
}

Vec3 vector3(const json& j, const char* key, const std::string& source) {
  if (!j.contains(key)) throw InputError(fmt::format("{}: \"{}\" is missing", source, key));
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
    throw InputError(fmt::format("{}: \"{}\" must be an array of 3 numbers, found {}", source, key, a.dump()));
  return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
}

// Sets `target` from j[key] when present; a key that does not apply to the probe's type is an error.
void optional_number(const json& j, const char* key, bool applies, const char* type, double& target,
                     const std::string& source) {
  if (!j.contains(key)) return;
  if (!applies) throw InputError(fmt::format("{}: \"{}\" does not apply to a {} probe", source, key, type));
  target = number(j, key, source);
}

ProbeType parse_type(const std::string& name, const std::string& source) {
  for (ProbeType t : {ProbeType::Linear, ProbeType::Curvilinear, ProbeType::Phased})
    if (name == probe_type_name(t)) return t;
  if (name == "convex") return ProbeType::Curvilinear;
  if (name == "sector") return ProbeType::Phased;
  throw InputError(
      fmt::format("{}: \"type\" must be \"linear\", \"curvilinear\" (or \"convex\") or \"phased\" (or "
                  "\"sector\"), found \"{}\"",
                  source, name));
}

}  // namespace

Probe parse_probe_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number too large
    throw InputError(fmt::format("{}: not valid JSON: {}", source, e.what()));
  }
  if (!j.is_object()) throw InputError(fmt::format("{}: expected a JSON object", source));
  static const char* const kKeys[] = {"type",       "preset",   "centre",    "axis",    "lateral",     "depth_mm",
                                      "spacing_mm", "width_mm", "radius_mm", "fov_deg", "aperture_mm", "elevation_mm"};
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known)
      throw InputError(
          fmt::format("{}: unknown key \"{}\" (expected type, preset, centre, axis, lateral, depth_mm, "
                      "spacing_mm, width_mm, radius_mm, fov_deg, aperture_mm, elevation_mm)",
                      source, key));
  }
  Probe p;
  bool typed = false;
  if (j.contains("preset")) {
    if (!j["preset"].is_string()) throw InputError(fmt::format("{}: \"preset\" must be a string", source));
    try {
      p = probe_preset(j["preset"].get<std::string>());
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {}", source, e.what()));
    }
    typed = true;
  }
  if (j.contains("type")) {
    if (!j["type"].is_string()) throw InputError(fmt::format("{}: \"type\" must be a string", source));
    const ProbeType type = parse_type(j["type"].get<std::string>(), source);
    if (typed && type != p.type())
      throw InputError(fmt::format("{}: \"type\" {} contradicts preset \"{}\", a {} probe", source,
                                   probe_type_name(type), j["preset"].get<std::string>(), probe_type_name(p.type())));
    if (!typed) {
      if (type == ProbeType::Curvilinear) p.shape = CurvilinearProbe{};
      if (type == ProbeType::Phased) p.shape = PhasedProbe{};
      // A typed probe without a preset must give its sizes: no silent defaults for geometry.
      const char* required[] = {"depth_mm", "spacing_mm", type == ProbeType::Linear ? "width_mm" : "fov_deg",
                                type == ProbeType::Curvilinear ? "radius_mm" : nullptr};
      for (const char* key : required)
        if (key != nullptr && !j.contains(key))
          throw InputError(fmt::format("{}: \"{}\" is missing (required for a {} probe without a preset)", source, key,
                                       probe_type_name(type)));
    }
    typed = true;
  }
  if (!typed) throw InputError(fmt::format("{}: give the probe's \"type\" or a \"preset\"", source));

  p.pose.centre = vector3(j, "centre", source);
  p.pose.axis = vector3(j, "axis", source);
  p.pose.lateral = vector3(j, "lateral", source);
  if (j.contains("depth_mm")) p.depth_mm = number(j, "depth_mm", source);
  if (j.contains("spacing_mm")) p.spacing_mm = number(j, "spacing_mm", source);
  if (j.contains("elevation_mm")) p.elevation_mm = number(j, "elevation_mm", source);
  const char* type = probe_type_name(p.type());
  auto* linear = std::get_if<LinearProbe>(&p.shape);
  auto* convex = std::get_if<CurvilinearProbe>(&p.shape);
  auto* phased = std::get_if<PhasedProbe>(&p.shape);
  double unused = 0.0;
  optional_number(j, "width_mm", linear != nullptr, type, linear ? linear->width_mm : unused, source);
  optional_number(j, "radius_mm", convex != nullptr, type, convex ? convex->radius_mm : unused, source);
  optional_number(j, "fov_deg", linear == nullptr, type,
                  convex   ? convex->fov_deg
                  : phased ? phased->fov_deg
                           : unused,
                  source);
  optional_number(j, "aperture_mm", phased != nullptr, type, phased ? phased->aperture_mm : unused, source);
  p.validate(source);
  return p;
}

Probe read_probe_file(const std::filesystem::path& path) { return parse_probe_json(read_file(path), path.string()); }

std::string probe_to_json(const Probe& p) {
  const auto vec = [](const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j = {{"type", probe_type_name(p.type())}, {"centre", vec(p.pose.centre)}, {"axis", vec(p.pose.axis)},
            {"lateral", vec(p.pose.lateral)},    {"depth_mm", p.depth_mm},       {"spacing_mm", p.spacing_mm},
            {"elevation_mm", p.elevation_mm}};
  if (const auto* s = std::get_if<LinearProbe>(&p.shape)) j["width_mm"] = s->width_mm;
  if (const auto* s = std::get_if<CurvilinearProbe>(&p.shape)) j["radius_mm"] = s->radius_mm, j["fov_deg"] = s->fov_deg;
  if (const auto* s = std::get_if<PhasedProbe>(&p.shape)) j["fov_deg"] = s->fov_deg, j["aperture_mm"] = s->aperture_mm;
  return j.dump(2) + "\n";
}

}  // namespace warpslice
