#include "warpslice/models/setup_file.hpp"

#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice {
namespace {

using nlohmann::json;

class Parser {
 public:
  Parser(std::string source, const Mesh& mesh) : m_source(std::move(source)), m_mesh(mesh) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(fmt::format("{}: \"{}\" {}", m_source, where, what));
  }

  void only_keys(const json& object, const std::string& where, std::initializer_list<const char*> allowed) const {
    if (!object.is_object()) fail(where, "must be an object");
    for (const auto& [key, value] : object.items()) {
      bool known = false;
      for (const char* a : allowed) known |= key == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(where.empty() ? key : where + "." + key, fmt::format("is not a known key (expected one of: {})", list));
      }
    }
  }

  double number(const json& j, const std::string& where) const {
    if (!j.is_number() || !std::isfinite(j.get<double>())) fail(where, "must be a finite number");
    return j.get<double>();
  }

  Vec3 vector3(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 3) fail(where, "must be an array of 3 numbers");
    return {number(j[0], where), number(j[1], where), number(j[2], where)};
  }

  std::string text(const json& j, const std::string& where) const {
    if (!j.is_string()) fail(where, "must be a string");
    return j.get<std::string>();
  }

  // A list of node ids or a geometric selector.
  std::vector<std::int32_t> nodes(const json& j, const std::string& where) const {
    std::vector<std::int32_t> ids;
    if (j.is_array()) {
      for (const json& v : j) {
        if (!v.is_number_integer()) fail(where, fmt::format("must list integer node ids, found {}", v.dump()));
        const auto id = v.get<std::int64_t>();
        if (id < 0 || static_cast<std::size_t>(id) >= m_mesh.num_nodes())
          fail(where, fmt::format("lists node {}, but the mesh has nodes 0 to {}", id, m_mesh.num_nodes() - 1));
        ids.push_back(static_cast<std::int32_t>(id));
      }
      return ids;
    }
    only_keys(j, where, {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max", "boundary"});
    Vec3 lo = Vec3::Constant(-std::numeric_limits<double>::infinity()), hi = -lo;
    const char* axes = "xyz";
    for (int a = 0; a < 3; ++a) {
      const std::string name(1, axes[a]);
      if (j.contains(name + "_min")) lo[a] = number(j[name + "_min"], where + "." + name + "_min");
      if (j.contains(name + "_max")) hi[a] = number(j[name + "_max"], where + "." + name + "_max");
    }
    bool boundary_only = false;
    if (j.contains("boundary")) {
      if (!j["boundary"].is_boolean()) fail(where + ".boundary", "must be true or false");
      boundary_only = j["boundary"].get<bool>();
    }
    const auto boundary = m_mesh.boundary_nodes();
    for (std::size_t n = 0; n < m_mesh.num_nodes(); ++n) {
      const Vec3& x = m_mesh.rest_nodes()[n];
      if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) continue;
      if (boundary_only && !std::binary_search(boundary.begin(), boundary.end(), static_cast<std::int32_t>(n)))
        continue;
      ids.push_back(static_cast<std::int32_t>(n));
    }
    if (ids.empty()) fail(where, "selects no node");
    return ids;
  }

 private:
  std::string m_source;
  const Mesh& m_mesh;
};

}  // namespace

DeformationSetup parse_setup_json(const std::string& text, const std::string& source, const Mesh& mesh,
                                  const UnstructuredGrid& grid) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number too large
    throw InputError(fmt::format("{}: not valid JSON: {}", source, e.what()));
  }
  const Parser p(source, mesh);
  p.only_keys(j, "",
              {"units", "materials", "cell_material_field", "cell_material", "fixed", "prescribed", "forces", "probe"});

  double e_scale = 1.0, force_scale = 1.0;  // to kPa and mN
  if (j.contains("units")) {
    p.only_keys(j["units"], "units", {"length", "E", "force"});
    const json& u = j["units"];
    if (u.contains("length") && p.text(u["length"], "units.length") != "mm")
      p.fail("units.length", "must be \"mm\" (meshes and volumes are in millimetres)");
    if (u.contains("E")) {
      const std::string e = p.text(u["E"], "units.E");
      const std::map<std::string, double> scales{{"Pa", 1e-3}, {"kPa", 1.0}, {"MPa", 1e3}};
      if (!scales.contains(e)) p.fail("units.E", fmt::format("is \"{}\"; use Pa, kPa or MPa", e));
      e_scale = scales.at(e);
    }
    if (u.contains("force")) {
      const std::string f = p.text(u["force"], "units.force");
      if (f != "mN" && f != "N") p.fail("units.force", fmt::format("is \"{}\"; use mN or N", f));
      force_scale = f == "N" ? 1e3 : 1.0;
    }
  }

  DeformationSetup setup;
  // Materials and which cells use them.
  if (!j.contains("materials") || !j["materials"].is_array() || j["materials"].empty())
    p.fail("materials", "must be a non-empty array of {name, E, nu}");
  std::map<std::int64_t, std::int32_t> by_id;
  for (std::size_t k = 0; k < j["materials"].size(); ++k) {
    const std::string where = fmt::format("materials[{}]", k);
    const json& m = j["materials"][k];
    p.only_keys(m, where, {"name", "id", "E", "nu"});
    if (!m.contains("E") || !m.contains("nu")) p.fail(where, "needs \"E\" and \"nu\"");
    Material material;
    material.name = m.contains("name") ? p.text(m["name"], where + ".name") : fmt::format("material {}", k);
    material.youngs_modulus = p.number(m["E"], where + ".E") * e_scale;
    material.poisson_ratio = p.number(m["nu"], where + ".nu");
    std::int64_t id = static_cast<std::int64_t>(k);
    if (m.contains("id")) {
      if (!m["id"].is_number_integer()) p.fail(where + ".id", "must be an integer");
      id = m["id"].get<std::int64_t>();
    }
    if (!by_id.emplace(id, static_cast<std::int32_t>(k)).second)
      p.fail(where + ".id", fmt::format("repeats id {}", id));
    setup.materials.materials.push_back(material);
  }
  std::vector<double> cell_ids;
  if (j.contains("cell_material_field") && j.contains("cell_material"))
    p.fail("cell_material", "and \"cell_material_field\" exclude each other");
  if (j.contains("cell_material_field")) {
    const std::string field = p.text(j["cell_material_field"], "cell_material_field");
    const auto it = grid.cell_data.find(field);
    if (it == grid.cell_data.end() || it->second.components != 1)
      p.fail("cell_material_field",
             fmt::format("names \"{}\", which the mesh has no one-component cell array of", field));
    cell_ids = it->second.values;
  } else if (j.contains("cell_material")) {
    if (!j["cell_material"].is_array()) p.fail("cell_material", "must be an array of material ids");
    for (const json& v : j["cell_material"]) cell_ids.push_back(p.number(v, "cell_material"));
  } else if (setup.materials.materials.size() == 1) {
    cell_ids.assign(mesh.num_elements(), static_cast<double>(by_id.begin()->first));
  } else {
    p.fail("materials",
           "lists several materials: say which cells use which with \"cell_material_field\" or \"cell_material\"");
  }
  if (cell_ids.size() != mesh.num_elements())
    p.fail("cell_material", fmt::format("gives {} ids for {} cells", cell_ids.size(), mesh.num_elements()));
  for (std::size_t e = 0; e < cell_ids.size(); ++e) {
    const auto id = static_cast<std::int64_t>(std::llround(cell_ids[e]));
    const auto it = by_id.find(id);
    if (it == by_id.end()) p.fail("materials", fmt::format("has no material with id {} (used by cell {})", id, e));
    setup.materials.element_material.push_back(it->second);
  }
  setup.materials.validate(mesh, source);

  // Boundary conditions.
  if (j.contains("fixed")) setup.conditions.fixed = p.nodes(j["fixed"], "fixed");
  if (j.contains("prescribed")) {
    if (!j["prescribed"].is_array()) p.fail("prescribed", "must be an array");
    for (std::size_t k = 0; k < j["prescribed"].size(); ++k) {
      const std::string where = fmt::format("prescribed[{}]", k);
      const json& item = j["prescribed"][k];
      p.only_keys(item, where, {"name", "nodes", "u"});
      if (!item.contains("nodes") || !item.contains("u")) p.fail(where, "needs \"nodes\" and \"u\"");
      const json& u = item["u"];
      if (!u.is_array() || u.size() != 3) p.fail(where + ".u", "must be an array of 3 numbers or nulls");
      std::array<std::optional<double>, 3> value;
      for (int a = 0; a < 3; ++a)
        if (!u[a].is_null()) value[a] = p.number(u[a], where + ".u");
      for (std::int32_t n : p.nodes(item["nodes"], where + ".nodes")) setup.conditions.prescribed.push_back({n, value});
    }
  }
  if (j.contains("forces")) {
    if (!j["forces"].is_array()) p.fail("forces", "must be an array");
    for (std::size_t k = 0; k < j["forces"].size(); ++k) {
      const std::string where = fmt::format("forces[{}]", k);
      const json& item = j["forces"][k];
      p.only_keys(item, where, {"name", "nodes", "f"});
      if (!item.contains("nodes") || !item.contains("f")) p.fail(where, "needs \"nodes\" and \"f\"");
      const Vec3 f = p.vector3(item["f"], where + ".f") * force_scale;
      for (std::int32_t n : p.nodes(item["nodes"], where + ".nodes")) setup.conditions.forces.push_back({n, f});
    }
  }
  if (j.contains("probe")) {
    const json& probe = j["probe"];
    p.only_keys(probe, "probe", {"centre", "axis", "lateral", "half_length", "half_width", "radius", "depth"});
    for (const char* key : {"centre", "axis", "lateral", "half_length", "half_width", "depth"})
      if (!probe.contains(key)) p.fail(std::string("probe.") + key, "is missing");
    ProbeFace face;
    face.centre = p.vector3(probe["centre"], "probe.centre");
    face.axis = p.vector3(probe["axis"], "probe.axis");
    face.lateral = p.vector3(probe["lateral"], "probe.lateral");
    face.half_length = p.number(probe["half_length"], "probe.half_length");
    face.half_width = p.number(probe["half_width"], "probe.half_width");
    face.radius = probe.contains("radius") ? p.number(probe["radius"], "probe.radius") : 0.0;
    face.depth = p.number(probe["depth"], "probe.depth");
    face.validate(source + ": probe");
    const auto contact = probe_contact(mesh, face);
    if (contact.empty() && face.depth > 0.0) p.fail("probe", "touches no boundary node of the mesh");
    setup.conditions.prescribed.insert(setup.conditions.prescribed.end(), contact.begin(), contact.end());
    setup.probe = face;
  }
  setup.conditions.validate(mesh.num_nodes(), source);
  return setup;
}

DeformationSetup read_setup_file(const std::filesystem::path& path, const Mesh& mesh, const UnstructuredGrid& grid) {
  return parse_setup_json(read_file(path), path.string(), mesh, grid);
}

}  // namespace warpslice
