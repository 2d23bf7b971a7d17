#pragma once
#include <filesystem>

#include "warpslice/core/unstructured_grid.hpp"

namespace warpslice {

/// Reads a mesh by its extension: .vtu, .vtk, .node or .ele.
UnstructuredGrid read_mesh_file(const std::filesystem::path& path);
/// Writes a mesh by its extension: .vtu (appended raw binary) or .vtk (legacy ASCII).
void write_mesh_file(const std::filesystem::path& path, const UnstructuredGrid& grid);

}  // namespace warpslice
