#pragma once
// TetGen's .node/.ele files (either numbering base); a region attribute becomes "material_id".
#include <filesystem>

#include "warpslice/core/unstructured_grid.hpp"

namespace warpslice {

/// `path` names either file or their common stem; both must exist.
UnstructuredGrid read_tetgen_files(const std::filesystem::path& path);

}  // namespace warpslice
