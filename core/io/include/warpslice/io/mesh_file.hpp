#pragma once
#include <filesystem>

#include "warpslice/core/unstructured_grid.hpp"

namespace warpslice {

/// Reads a mesh by its extension: .vtu, .vtk, .msh (Gmsh), .node or .ele.
UnstructuredGrid read_mesh_file(const std::filesystem::path& path);
/// Writes a mesh by its extension: .vtu (appended raw binary), .vtk (legacy ASCII) or .msh (MSH 4.1 ASCII).
void write_mesh_file(const std::filesystem::path& path, const UnstructuredGrid& grid);

}  // namespace warpslice
