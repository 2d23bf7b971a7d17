#pragma once
// The content of an unstructured-grid file as read, before any validation.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "warpslice/core/types.hpp"

namespace warpslice {

/// A named array of `components` values per tuple, stored tuple-major.
struct DataArray {
  int components = 1;
  std::vector<double> values;
  std::size_t num_tuples() const { return components > 0 ? values.size() / components : 0; }
};

/// Points, cells (VTK cell types and connectivity) and point and cell data, as a file holds them.
struct UnstructuredGrid {
  std::vector<Vec3> points;
  std::vector<std::uint8_t> cell_types;    ///< VTK cell type per cell (10 tet, 24 quadratic tet, 12 hex)
  std::vector<std::int64_t> cell_offsets;  ///< #cells+1 offsets into connectivity
  std::vector<std::int64_t> connectivity;  ///< point ids of all cells, concatenated
  std::map<std::string, DataArray> point_data;
  std::map<std::string, DataArray> cell_data;

  std::size_t num_cells() const { return cell_types.size(); }
};

}  // namespace warpslice
