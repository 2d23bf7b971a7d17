#pragma once
// The setup file (JSON) of a deformation run: materials and boundary conditions, shared by the
// CLI and the tests. Example:
//   {"units": {"length": "mm", "E": "kPa", "force": "mN"},
//    "materials": [{"name": "gel", "E": 15.0, "nu": 0.48}, {"name": "inclusion", "E": 5.0, "nu": 0.48}],
//    "cell_material_field": "material_id",
//    "fixed": {"z_max": 0.0},
//    "prescribed": [{"name": "probe", "nodes": [10, 11], "u": [0, 0, -5.0]}],
//    "forces": [{"name": "tip", "nodes": [7], "f": [0, 0, -1.0]}],
//    "probe": {"centre": [30, 45, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0],
//              "half_length": 19, "half_width": 5, "radius": 0, "depth": 5}}
// Node lists are 0-based point ids, or a selector {"x_min", "x_max", "y_min", "y_max", "z_min",
// "z_max", "boundary"} that picks the nodes whose rest position lies within every bound given
// (inclusive; "boundary": true keeps boundary nodes only). A null component of "u" leaves it free.
// Materials are matched to cells by "id" (default: their index) through "cell_material_field"
// (a cell-data array of the mesh) or "cell_material" (a list, one id per cell); with one material
// and neither, every cell uses it.
#include <filesystem>
#include <optional>
#include <string>

#include "warpslice/core/mesh.hpp"
#include "warpslice/models/boundary_conditions.hpp"
#include "warpslice/models/material.hpp"
#include "warpslice/models/probe_contact.hpp"

namespace warpslice {

struct DeformationSetup {
  MaterialMap materials;
  BoundaryConditions conditions;  ///< probe contact, if any, already included
  std::optional<ProbeFace> probe;
};

/// Throws InputError naming `source` and the key for unknown keys, wrong types, unknown units,
/// ids out of range, missing materials and conflicting constraints.
DeformationSetup parse_setup_json(const std::string& text, const std::string& source, const Mesh& mesh,
                                  const UnstructuredGrid& grid);
DeformationSetup read_setup_file(const std::filesystem::path& path, const Mesh& mesh, const UnstructuredGrid& grid);

}  // namespace warpslice
