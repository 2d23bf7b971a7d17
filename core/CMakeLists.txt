# Mesh, volume, image plane, the slicer and file I/O. Third-party headers stay in .cpp files.
warpslice_add_library(core
  SOURCES
    src/error.cpp
    src/image_plane.cpp
    src/isolated_call.cpp
    src/io/atomic_file.cpp
    src/io/base64.cpp
    src/io/dicom_file_layout.cpp
    src/io/dicom_series.cpp
    src/io/gmsh_mesh.cpp
    src/io/image_file.cpp
    src/io/legacy_vtk.cpp
    src/io/mesh_file.cpp
    src/io/metaimage.cpp
    src/io/nifti.cpp
    src/io/output_set.cpp
    src/io/plane_file.cpp
    src/io/surface_file.cpp
    src/io/tetgen_files.cpp
    src/io/volume_file.cpp
    src/io/vtu.cpp
    src/io/zlib_codec.cpp
    src/memory_budget.cpp
    src/mesh.cpp
    src/voxel_mesh.cpp
    src/parallel.cpp
    src/pixel_mask.cpp
    src/probe_pose.cpp
    src/sampling.cpp
    src/slicer.cpp
    src/volume.cpp
  PUBLIC warpslice_elements Eigen3::Eigen
  PRIVATE fmt::fmt OpenMP::OpenMP_CXX tinyxml2::tinyxml2 ZLIB::ZLIB PNG::PNG OpenEXR::OpenEXR
          nlohmann_json::nlohmann_json warpslice_nifti2 OpenMeshCore gdcmMSFF)
# Shared edges must give bit-identical crossings wherever they are evaluated: no FMA contraction.
target_compile_options(warpslice_core PRIVATE -ffp-contract=off)
