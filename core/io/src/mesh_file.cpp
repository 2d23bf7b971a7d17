#include "warpslice/io/mesh_file.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/gmsh_mesh.hpp"
#include "warpslice/io/tetgen_files.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"

namespace warpslice {

UnstructuredGrid read_mesh_file(const std::filesystem::path& path) {
  const std::string ext = file_extension(path);
  if (ext == ".vtu") return read_vtu(path);
  if (ext == ".vtk") return read_legacy_vtk(path);
  if (ext == ".msh") return read_gmsh(path);
  if (ext == ".node" || ext == ".ele") return read_tetgen_files(path);
  throw InputError(fmt::format("{}: unknown mesh format \"{}\"; use .vtu, .vtk, Gmsh .msh or TetGen .node/.ele",
                               path.string(), ext));
}

void write_mesh_file(const std::filesystem::path& path, const UnstructuredGrid& grid) {
  const std::string ext = file_extension(path);
  if (ext == ".vtu") return write_vtu(path, grid);
  if (ext == ".vtk") return write_legacy_vtk(path, grid);
  if (ext == ".msh") return write_gmsh(path, grid);
  throw InputError(fmt::format("{}: meshes are written as .vtu, .vtk or Gmsh .msh", path.string()));
}

}  // namespace warpslice
