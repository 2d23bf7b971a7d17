#pragma once
// VTK unstructured grids: XML .vtu and legacy .vtk, as ParaView, VTK and meshio write them.
#include <filesystem>

#include "warpslice/core/unstructured_grid.hpp"

namespace warpslice {

/// Reads a .vtu: ascii, inline base64 binary or appended (raw or base64) data, UInt32 or UInt64
/// headers, either byte order, with or without zlib compression. Throws InputError naming the
/// file and the element or array at fault.
UnstructuredGrid read_vtu(const std::filesystem::path& path);

enum class VtuEncoding { Ascii, Binary, Appended };

struct VtuWriteOptions {
  VtuEncoding encoding = VtuEncoding::Appended;
  bool compress = false;         ///< zlib (vtkZLibDataCompressor); not with Ascii
  bool base64_appended = false;  ///< appended data base64-encoded instead of raw
};

void write_vtu(const std::filesystem::path& path, const UnstructuredGrid& grid, const VtuWriteOptions& options = {});

/// Reads a legacy .vtk UNSTRUCTURED_GRID (ASCII or BINARY; versions up to 5.1), with POINT_DATA
/// and CELL_DATA given as SCALARS, VECTORS or FIELD arrays.
UnstructuredGrid read_legacy_vtk(const std::filesystem::path& path);

/// Writes a legacy ASCII .vtk (version 4.2) with every point and cell data array as FIELD data.
void write_legacy_vtk(const std::filesystem::path& path, const UnstructuredGrid& grid);

}  // namespace warpslice
