// Volumes: a numpy array of voxels in its LPS frame (spacing, origin, direction), read from and
// written to the library's formats. The array is (k, j, i), x fastest, as SimpleITK's
// GetArrayViewFromImage gives it.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/metaimage.hpp"
#include "warpslice/io/volume_file.hpp"

namespace warpslice::python {
namespace {

// An array's voxels as the volume's: borrowed when the array is C-ordered and aligned (numpy's
// memory, kept alive by the volume), else copied once into a C-ordered buffer of the volume's own.
template <class T>
std::shared_ptr<Volume> volume_of_type(const py::array& array, const VolumeGeometry& g, bool copy) {
  const int flags = py::detail::array_proxy(array.ptr())->flags;
  const bool borrowable =
      (flags & py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_) && (flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_);
  if (!copy && borrowable) {
    // The last reference may go from any thread: the array is let go with the GIL held.
    std::shared_ptr<const void> owner(new py::object(array), [](const void* p) {
      py::gil_scoped_acquire gil;
      delete static_cast<const py::object*>(p);
    });
    const std::span<const T> voxels(static_cast<const T*>(array.data()), static_cast<std::size_t>(array.size()));
    return std::make_shared<Volume>(g, VoxelSpan(voxels), std::move(owner), "numpy array");
  }
  const auto typed = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array);
  return std::make_shared<Volume>(g, std::vector<T>(typed.data(), typed.data() + typed.size()), "numpy array");
}

std::shared_ptr<Volume> volume_from_array(const py::array& array, const Vec3& spacing, const Vec3& origin,
                                          const Mat3& direction, bool copy) {
  if (array.ndim() != 3)
    throw InputError(fmt::format("Volume: expected a 3-D array (k, j, i), got {} dimensions", array.ndim()));
  VolumeGeometry g;
  g.size = {array.shape(2), array.shape(1), array.shape(0)};
  g.spacing = spacing, g.origin = origin, g.direction = direction;
  const py::dtype type = array.dtype();
  if (type.is(py::dtype::of<std::uint8_t>())) return volume_of_type<std::uint8_t>(array, g, copy);
  if (type.is(py::dtype::of<std::int16_t>())) return volume_of_type<std::int16_t>(array, g, copy);
  if (type.is(py::dtype::of<std::uint16_t>())) return volume_of_type<std::uint16_t>(array, g, copy);
  if (type.is(py::dtype::of<float>())) return volume_of_type<float>(array, g, copy);
  throw InputError(fmt::format("Volume: voxels of dtype {} are not supported; use uint8, int16, uint16 or float32",
                               py::str(static_cast<py::handle>(type)).cast<std::string>()));
}

py::array voxel_view(py::object self) {
  const Volume& v = self.cast<const Volume&>();
  const Index3 n = v.geometry().size;
  return std::visit(
      [&](const auto& buffer) {
        using T = typename std::decay_t<decltype(buffer)>::value_type;
        py::array_t<T> view({n[2], n[1], n[0]},
                            {static_cast<py::ssize_t>(sizeof(T)) * n[0] * n[1],
                             static_cast<py::ssize_t>(sizeof(T)) * n[0], static_cast<py::ssize_t>(sizeof(T))},
                            buffer.data(), self);
        make_read_only(view);
        return py::array(view);
      },
      v.voxel_data());
}

std::uintptr_t buffer_address(const Volume& v) {
  return std::visit([](const auto& buffer) { return reinterpret_cast<std::uintptr_t>(buffer.data()); }, v.voxel_data());
}

}  // namespace

void bind_volumes(py::module_& m) {
  py::class_<Volume, std::shared_ptr<Volume>>(m, "Volume",
                                              "A reference volume: voxels on a regular grid in an LPS frame (mm).")
      .def(py::init(&volume_from_array), py::arg("array"), py::arg("spacing") = Vec3(1, 1, 1),
           py::arg("origin") = Vec3(0, 0, 0), py::arg("direction") = Mat3::Identity(), py::arg("copy") = false,
           "From a (k, j, i) array of uint8, int16, uint16 or float32 voxels. Voxel (i, j, k) lies at origin + "
           "direction @ (spacing * (i, j, k)). A C-ordered, aligned array is not copied: the volume reads its "
           "memory (and keeps it alive), so writing to the array changes the volume; any other layout, or "
           "copy=True, is copied once.")
      .def_property_readonly("array", &voxel_view, "the voxels as a read-only (k, j, i) view (no copy)")
      .def_property_readonly("buffer_address", &buffer_address, "address of the voxel buffer (to check for copies)")
      .def_property_readonly("borrows", &Volume::borrows_voxels,
                             "whether the voxels are a numpy array's memory rather than the volume's own")
      .def_property_readonly("spacing", [](const Volume& v) { return v.geometry().spacing; })
      .def_property_readonly("origin", [](const Volume& v) { return v.geometry().origin; })
      .def_property_readonly("direction", [](const Volume& v) { return v.geometry().direction; })
      .def_property_readonly(
          "size", [](const Volume& v) { return v.geometry().size; }, "(i, j, k) voxel counts")
      .def_property_readonly("voxel_type", [](const Volume& v) { return std::string(voxel_type_name(v.type())); })
      .def("__repr__", [](const Volume& v) {
        const VolumeGeometry& g = v.geometry();
        return fmt::format("<warpslice.Volume: {} x {} x {} {} voxels of {} x {} x {} mm>", g.size[0], g.size[1],
                           g.size[2], voxel_type_name(v.type()), g.spacing.x(), g.spacing.y(), g.spacing.z());
      });
  m.def(
      "read_volume",
      [](const std::filesystem::path& path) {
        py::gil_scoped_release unlocked;
        return std::make_shared<Volume>(read_volume(path));
      },
      py::arg("path"), "Reads a MetaImage (.mha, .mhd), NIfTI (.nii, .nii.gz) or a folder's DICOM series.");
  m.def(
      "write_volume",
      [](const std::filesystem::path& path, const Volume& volume, bool compress) {
        const std::string ext = path.extension().string();
        if (ext != ".mha" && ext != ".mhd")
          throw InputError(fmt::format("{}: volumes are written as MetaImage (.mha, .mhd)", path.string()));
        py::gil_scoped_release unlocked;
        write_metaimage(path, volume, compress);
      },
      py::arg("path"), py::arg("volume"), py::arg("compress") = false, "Writes a MetaImage atomically.");
}

}  // namespace warpslice::python
