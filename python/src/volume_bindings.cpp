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

// Whether an array's memory lives as long as the array: numpy's own (at the root of its views), or
// a bytes, bytearray or mmap object's. Not a view of memory nothing owns, such as SimpleITK's
// GetArrayViewFromImage gives (valid while its image lives, which a volume cannot keep alive).
bool memory_lives_with(const py::array& array) {
  py::object at = array;
  while (py::isinstance<py::array>(at)) {
    if (py::detail::array_proxy(at.ptr())->flags & py::detail::npy_api::NPY_ARRAY_OWNDATA_) return true;
    py::object base = at.attr("base");
    if (base.is_none()) return false;
    at = base;
  }
  const py::object mmap = py::module_::import("mmap").attr("mmap");
  return py::isinstance<py::bytes>(at) || py::isinstance<py::bytearray>(at) || py::isinstance(at, mmap);
}

// An array's voxels as the volume's: borrowed (no copy, the array kept alive by the volume) when
// it is C-ordered and aligned, and its memory lives with it or `copy` is False; else copied once
// into a C-ordered buffer of the volume's own.
template <class T>
std::shared_ptr<Volume> volume_of_type(const py::array& array, const VolumeGeometry& g, const py::object& copy) {
  const int flags = array.flags();
  const bool layout = (flags & py::array::c_style) && (flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_);
  const bool borrow = copy.is_none() ? layout && memory_lives_with(array) : !copy.cast<bool>() && layout;
  if (borrow) {
    // Released with the GIL held, from whichever thread lets the volume go last; no lock may be
    // held then. After the interpreter has gone there is nothing left to release.
    std::shared_ptr<const void> owner(new py::object(array), [](const void* p) {
      auto* object = static_cast<py::object*>(const_cast<void*>(p));
      if (!Py_IsInitialized()) {
        object->release();  // leaked: its memory went with the interpreter
        delete object;
        return;
      }
      py::gil_scoped_acquire gil;
      delete object;
    });
    const std::span<const T> voxels(static_cast<const T*>(array.data()), static_cast<std::size_t>(array.size()));
    return std::make_shared<Volume>(g, VoxelSpan(voxels), std::move(owner), "numpy array");
  }
  const auto typed = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array);
  return std::make_shared<Volume>(g, std::vector<T>(typed.data(), typed.data() + typed.size()), "numpy array");
}

std::shared_ptr<Volume> volume_from_array(const py::array& array, const Vec3& spacing, const Vec3& origin,
                                          const Mat3& direction, const py::object& copy) {
  if (array.ndim() != 3)
    throw InputError(fmt::format("Volume: expected a 3-D array (k, j, i), got {} dimensions", array.ndim()));
  if (!copy.is_none() && !py::isinstance<py::bool_>(copy)) throw InputError("Volume: copy must be None, True or False");
  VolumeGeometry g;
  g.size = {array.shape(2), array.shape(1), array.shape(0)};
  g.spacing = spacing, g.origin = origin, g.direction = direction;
  // Equivalent types (numpy's test), not the same dtype object: an unpickled float32 array is one.
  if (py::isinstance<py::array_t<std::uint8_t>>(array)) return volume_of_type<std::uint8_t>(array, g, copy);
  if (py::isinstance<py::array_t<std::int16_t>>(array)) return volume_of_type<std::int16_t>(array, g, copy);
  if (py::isinstance<py::array_t<std::uint16_t>>(array)) return volume_of_type<std::uint16_t>(array, g, copy);
  if (py::isinstance<py::array_t<float>>(array)) return volume_of_type<float>(array, g, copy);
  throw InputError(
      fmt::format("Volume: voxels of dtype {} are not supported; use uint8, int16, uint16 or float32 "
                  "in the machine's byte order",
                  py::str(static_cast<py::handle>(array.dtype())).cast<std::string>()));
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
           py::arg("origin") = Vec3(0, 0, 0), py::arg("direction") = Mat3::Identity(), py::arg("copy") = py::none(),
           "From a (k, j, i) array of uint8, int16, uint16 or float32 voxels. Voxel (i, j, k) lies at origin + "
           "direction @ (spacing * (i, j, k)). copy=None: a C-ordered, aligned array whose memory lives with it "
           "(numpy's own, or a bytes or mmap object's) is not copied: the volume reads it and keeps the array "
           "alive, so writing to the array changes the volume; a view of memory nothing owns (SimpleITK's "
           "GetArrayViewFromImage) and any other layout are copied once. copy=False borrows any C-ordered, "
           "aligned array (keep what owns its memory alive); copy=True always copies.")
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
