// warpslice info: the geometry of a volume or a mesh as JSON, so that scripts can place planes,
// probes and meshes in a file's physical frame (LPS, mm).
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/volume_file.hpp"

namespace warpslice::cli {
namespace {

using nlohmann::json;

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json volume_info(const Volume& volume) {
  const VolumeGeometry& g = volume.geometry();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 index(corner & 1 ? double(g.size[0] - 1) : 0.0, corner & 2 ? double(g.size[1] - 1) : 0.0,
                     corner & 4 ? double(g.size[2] - 1) : 0.0);
    const Vec3 w = g.world_from_index(index);
    lo = lo.cwiseMin(w), hi = hi.cwiseMax(w);
  }
  const auto [low, high] = volume.value_range();
  json direction = json::array();
  for (int c = 0; c < 3; ++c) direction.push_back(vec(g.direction.col(c)));
  return {{"kind", "volume"},
          {"voxel_type", voxel_type_name(volume.type())},
          {"size", {g.size[0], g.size[1], g.size[2]}},
          {"spacing", vec(g.spacing)},
          {"origin", vec(g.origin)},
          {"direction_columns", direction},
          {"centre",
           vec(g.world_from_index(Vec3(double(g.size[0] - 1), double(g.size[1] - 1), double(g.size[2] - 1)) / 2))},
          {"voxel_centre_bounds", {vec(lo), vec(hi)}},
          {"value_range", {low, high}}};
}

}  // namespace

int run_info(const InfoArgs& args) {
  const std::string ext = file_extension(args.file);
  json j;
  if (std::filesystem::is_directory(args.file) || ext == ".mha" || ext == ".mhd" || ext == ".nii" || ext == ".nii.gz" ||
      ext == ".hdr" || ext == ".hdr.gz") {
    j = volume_info(read_volume(args.file));
  } else {
    const UnstructuredGrid grid = read_mesh_file(args.file);
    const Mesh mesh = Mesh::from_grid(grid, args.file.string());
    const auto [lo, hi] = mesh.rest_bounds();
    json arrays = json::array();
    for (const auto& [name, a] : grid.point_data) arrays.push_back(name);
    // Elements per material id (a file's material_id cell data, or Gmsh's physical volumes).
    std::map<std::int32_t, std::size_t> materials;
    for (std::int32_t label : mesh.labels()) ++materials[label];
    json material_counts = json::object();
    for (const auto& [label, count] : materials) material_counts[std::to_string(label)] = count;
    json per_type = json::object();
    for (const ElementType type : mesh.types_present())
      per_type[element_type_plural(type)] = mesh.num_elements_of(type);
    j = {{"kind", "mesh"},
         {"element_type", mesh.is_mixed() ? "mixed" : element_type_plural(mesh.element_type())},
         {"elements_per_type", per_type},
         {"nodes", mesh.num_nodes()},
         {"elements", mesh.num_elements()},
         {"elements_per_material", material_counts},
         {"reoriented_elements", mesh.num_reoriented()},
         {"rest_bounds", {vec(lo), vec(hi)}},
         {"point_data", arrays}};
  }
  j["file"] = args.file.string();
  fmt::print("{}\n", j.dump(2));
  return 0;
}

}  // namespace warpslice::cli
