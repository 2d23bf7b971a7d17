// The bad-input table: malformed, oversized and adversarial inputs to every reader and
// subcommand, as a hostile user would give them. Each case asserts the exit status (1 bad input,
// 2 bad usage), that stderr is exactly one "warpslice: error: ..." line mentioning what is wrong,
// that no output appeared, no temporary was left, and no file that existed changed.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/metaimage.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice {
namespace {

struct Case {
  const char* name;
  std::map<std::string, std::string> files;  ///< written into the case's folder before the run
  std::string arguments;                     ///< "{d}" is the case's folder
  int status;                                ///< 1 bad input, 2 bad usage
  std::string mentions;                      ///< the message contains one of these ('|' between)
};

struct Result {
  int status = -1;
  std::string out, err;
};

Result run_cli(const std::string& arguments, const std::filesystem::path& dir) {
  const auto err_file = dir.parent_path() / (dir.filename().string() + ".stderr");
  const std::string command = fmt::format("cd {} && timeout 60 {} {} > /dev/null 2> {}", dir.string(), WARPSLICE_CLI,
                                          arguments, err_file.string());
  Result r;
  const int status = std::system(command.c_str());
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = read_file(err_file);
  std::filesystem::remove(err_file);
  return r;
}

std::string tet_vtu(const std::string& types, const std::string& connectivity, const std::string& points_attr = "4",
                    const std::string& points = "0 0 0 1 0 0 0 1 0 0 0 1",
                    const std::string& displacement = "0 0 0 0 0 0 0 0 0 0 0 0") {
  return fmt::format(R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
<UnstructuredGrid><Piece NumberOfPoints="{}" NumberOfCells="1">
<PointData><DataArray type="Float64" Name="displacement" NumberOfComponents="3" format="ascii">{}</DataArray></PointData>
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">{}</DataArray></Points>
<Cells><DataArray type="Int64" Name="connectivity" format="ascii">{}</DataArray>
<DataArray type="Int64" Name="offsets" format="ascii">4</DataArray>
<DataArray type="Float64" Name="types" format="ascii">{}</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>
)",
                     points_attr, displacement, points, connectivity, types);
}

// A VTU whose zlib header claims `claimed` bytes from a few compressed ones.
std::string lying_zlib_vtu(std::uint64_t claimed) {
  std::string header(32, '\0');
  const std::uint64_t words[4] = {1, claimed, claimed, 8};
  std::memcpy(header.data(), words, 32);
  std::string base64;
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const std::string raw = header + std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8);
  for (std::size_t k = 0; k < raw.size(); k += 3) {
    const auto byte = [&](std::size_t j) { return j < raw.size() ? static_cast<unsigned char>(raw[j]) : 0u; };
    const unsigned v = (byte(k) << 16) | (byte(k + 1) << 8) | byte(k + 2);
    base64 += table[(v >> 18) & 63];
    base64 += table[(v >> 12) & 63];
    base64 += k + 1 < raw.size() ? table[(v >> 6) & 63] : '=';
    base64 += k + 2 < raw.size() ? table[v & 63] : '=';
  }
  return fmt::format(R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64" compressor="vtkZLibDataCompressor">
<UnstructuredGrid><Piece NumberOfPoints="4" NumberOfCells="1">
<Points><DataArray type="Float64" NumberOfComponents="3" format="binary">{}</DataArray></Points>
</Piece></UnstructuredGrid></VTKFile>
)",
                     base64);
}

std::string legacy(const std::string& body) {
  return "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n" + body;
}
const std::string kPoints = "POINTS 4 double\n0 0 0 1 0 0 0 1 0 0 0 1\n";

std::string meta(const std::string& fields, const std::string& data = std::string(8, '\x01')) {
  return "ObjectType = Image\nNDims = 3\n" + fields + "ElementDataFile = LOCAL\n" + data;
}
const std::string kGeometry = "DimSize = 2 2 2\nElementSpacing = 1 1 1\nElementType = MET_UCHAR\n";

std::string nifti(float sform_x, std::int16_t datatype = 2, std::size_t data_bytes = 8) {
  std::string h(352, '\0');
  const auto put = [&](std::size_t at, auto v) { std::memcpy(h.data() + at, &v, sizeof v); };
  put(0, std::int32_t{348});
  const std::int16_t dims[8] = {3, 2, 2, 2, 1, 1, 1, 1};
  std::memcpy(h.data() + 40, dims, sizeof dims);
  put(70, datatype);
  put(72, std::int16_t{8});
  const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  std::memcpy(h.data() + 76, pixdim, sizeof pixdim);
  put(108, 352.0f);
  put(112, 1.0f);
  put(254, std::int16_t{1});
  const float srow[12] = {sform_x, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  std::memcpy(h.data() + 280, srow, sizeof srow);
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return h + std::string(data_bytes, '\x02');
}

const std::string kPlane = R"({"origin":[0,0,0],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1],"size":[4,4]})";
const std::string kSlice = "slice --mesh m.vtu --volume v.mha --plane p.json";
const std::string kPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\n";

std::vector<Case> cases() {
  const std::string node = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
  return {
      // Usage: exit 2, "(see warpslice --help)".
      {"no subcommand", {}, "", 2, "a subcommand is required"},
      {"unknown subcommand", {}, "frobnicate", 2, "unknown subcommand \"frobnicate\""},
      {"unknown option", {}, kSlice + " --out o.png --frobnicate 3", 2, "frobnicate"},
      {"interpolation not in the set", {}, kSlice + " --out o.png --interp bicubic", 2, "--interp: must be one of"},
      {"negative thread count", {}, kSlice + " --out o.png --threads -1", 2, "--threads: must be an integer from 0"},
      {"fractional thread count", {}, kSlice + " --out o.png --threads 1.5", 2, "got \"1.5\""},
      {"missing required option", {}, "slice --volume v.mha --plane p.json --out o.png", 2, "--mesh"},
      {"zero cells", {}, "mesh --box 1 1 1 --cells 0 1 1 --out o.vtu", 2, "--cells: must be an integer from 1"},
      {"bad model name",
       {},
       "deform --mesh m.vtu --setup s.json --out o.vtu --model rubber",
       2,
       "--model: must be one of"},
      {"bad element kind", {}, "mesh --box 1 1 1 --elements quad --out o.vtu", 2, "--elements: must be one of"},
      {"zero repeats", {}, kSlice + " --out o.png --repeat 0", 2, "--repeat: must be an integer from 1"},
      {"zero bench frames", {}, "bench --frames 0", 2, "--frames: must be an integer from 1"},
      {"bad slab mode", {}, kSlice + " --out o.png --slab-mm 2 --slab-mode median", 2, "--slab-mode: must be one of"},
      {"map tolerance out of range",
       {},
       kSlice + " --out o.png --map-tolerance 0",
       2,
       "--map-tolerance: must be a number in [1e-12, 1] mm"},
      {"negative run frames", {}, "run s.json --frames -3", 2, "--frames: must be an integer from 0"},
      {"bad memory size", {}, "--max-memory lots info v.mha", 2, "--max-memory"},
      {"escape in an argument", {}, "\"$(printf 'x\\033[31m')\"", 2, "\\x1b"},
      // Meshes.
      {"VTU cell type 266", {{"m.vtu", tet_vtu("266", "0 1 2 3")}}, kSlice + " --out o.png", 1, "type 266"},
      {"VTU fractional cell type", {{"m.vtu", tet_vtu("10.5", "0 1 2 3")}}, kSlice + " --out o.png", 1, "type 10.5"},
      {"VTU fractional connectivity", {{"m.vtu", tet_vtu("10", "0 1 2 2.5")}}, kSlice + " --out o.png", 1, "is 2.5"},
      {"VTU connectivity past the points",
       {{"m.vtu", tet_vtu("10", "0 1 2 4")}},
       kSlice + " --out o.png",
       1,
       "not a point"},
      {"VTU point count beyond its text",
       {{"m.vtu", tet_vtu("10", "0 1 2 3", "2000000000")}},
       kSlice + " --out o.png",
       1,
       "at most|memory budget"},
      {"VTU zlib header claiming 64 GiB",
       {{"m.vtu", lying_zlib_vtu(std::uint64_t{1} << 36)}},
       kSlice + " --out o.png",
       1,
       "compressed"},
      {"VTU nan among the points",
       {{"m.vtu", tet_vtu("10", "0 1 2 3", "4", "0 0 0 1 0 0 0 nan 0 0 0 1")}},
       kSlice + " --out o.png",
       1,
       "Points DataArray \"\": value 7 (point 2, y) is nan, not a finite number"},
      {"VTU nan in the displacement",
       {{"m.vtu", tet_vtu("10", "0 1 2 3", "4", "0 0 0 1 0 0 0 1 0 0 0 1", "0 0 0 0 0 0 0 0 0 0 0 -nan")}},
       kSlice + " --out o.png",
       1,
       "point data \"displacement\": the displacement of node 3 (values 9 to 11) is not all finite numbers"},
      {"VTU word among the numbers",
       {{"m.vtu", tet_vtu("10", "0 1 2 3", "4", "0 0 0 1 0 0 0 one 0 0 0 1")}},
       kSlice + " --out o.png",
       1,
       "value 7 is \"one\", not a number"},
      {"VTU not XML", {{"m.vtu", "<VTKFile><Unstructured"}}, kSlice + " --out o.png", 1, "not valid XML"},
      {"VTU of another data set type",
       {{"m.vtu", "<VTKFile type=\"ImageData\"/>"}},
       kSlice + " --out o.png",
       1,
       "ImageData"},
      {"legacy POINTS two billion",
       {{"m.vtk", legacy("POINTS 2000000000 double\n0 0 0\n")}},
       "slice --mesh m.vtk --volume v.mha --plane p.json --out o.png",
       1,
       "at most"},
      {"legacy cell type 266",
       {{"m.vtk", legacy(kPoints + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n266\n")}},
       "slice --mesh m.vtk --volume v.mha --plane p.json --out o.png",
       1,
       "type 266"},
      {"legacy fractional node id",
       {{"m.vtk", legacy(kPoints + "CELLS 1 5\n4 0 1 2 2.5\nCELL_TYPES 1\n10\n")}},
       "slice --mesh m.vtk --volume v.mha --plane p.json --out o.png",
       1,
       "node id 2.5"},
      {"legacy escape sequence in a keyword",
       {{"m.vtk", legacy(kPoints + "\x1b[2J\x1b[31mEVIL\n")}},
       "slice --mesh m.vtk --volume v.mha --plane p.json --out o.png",
       1,
       "\\x1b[2J"},
      {"legacy NUL in a keyword",
       {{"m.vtk", legacy(kPoints + std::string("AB\0CD_after_nul\n", 16))}},
       "slice --mesh m.vtk --volume v.mha --plane p.json --out o.png",
       1,
       "\\x00CD_after_nul"},
      {"legacy bad encoding",
       {{"m.vtk", "# vtk DataFile Version 4.2\nt\nHEX\n"}},
       "slice --mesh m.vtk --volume v.mha --plane p.json --out o.png",
       1,
       "ASCII or BINARY"},
      {"TetGen negative attribute count",
       {{"m.node", node}, {"m.ele", "1 4 -5\n1 1 2 3 4\n"}},
       "slice --mesh m.node --volume v.mha --plane p.json --out o.png",
       1,
       "attribute count is -5"},
      {"TetGen fractional tet count",
       {{"m.node", node}, {"m.ele", "1.5 4 0\n1 1 2 3 4\n"}},
       "slice --mesh m.node --volume v.mha --plane p.json --out o.png",
       1,
       "tetrahedron count is 1.5"},
      {"TetGen missing point",
       {{"m.node", node}, {"m.ele", "1 4 0\n1 1 2 3 9\n"}},
       "slice --mesh m.node --volume v.mha --plane p.json --out o.png",
       1,
       "refers to point 9"},
      {"TetGen point count beyond the file",
       {{"m.node", "4000000000 3 0 0\n"}, {"m.ele", "0 4 0\n"}},
       "slice --mesh m.node --volume v.mha --plane p.json --out o.png",
       1,
       "point count is 4000000000"},
      {"mesh is a directory", {{"m.vtu/", ""}}, kSlice + " --out o.png", 1, "directory"},
      {"mesh is missing", {}, "slice --mesh none.vtu --volume v.mha --plane p.json --out o.png", 1, "none.vtu"},
      {"mesh is /dev/zero",
       {},
       "slice --mesh zero.vtu --volume v.mha --plane p.json --out o.png",
       1,
       "not a regular file"},
      // Volumes.
      {"MetaImage 1000^3 with 4 KiB",
       {{"v.mha", meta("DimSize = 1000 1000 1000\nElementType = MET_FLOAT\n", std::string(4096, '\0'))}},
       kSlice + " --out o.png",
       1,
       "expected 4000000000 bytes"},
      {"MetaImage zlib claiming 1000^3",
       {{"v.mha",
         meta("DimSize = 1000 1000 1000\nElementType = MET_FLOAT\nCompressedData = True\n", std::string(64, '\x78'))}},
       kSlice + " --out o.png",
       1,
       "cannot come from"},
      {"MetaImage scaled direction",
       {{"v.mha", meta(kGeometry + "TransformMatrix = 2 0 0 0 1 0 0 0 1\n")}},
       kSlice + " --out o.png",
       1,
       "unit vector"},
      {"MetaImage fractional DimSize",
       {{"v.mha", meta("DimSize = 2.5 2 2\nElementType = MET_UCHAR\n")}},
       kSlice + " --out o.png",
       1,
       "DimSize"},
      {"MetaImage negative DimSize",
       {{"v.mha", meta("DimSize = -2 2 2\nElementType = MET_UCHAR\n")}},
       kSlice + " --out o.png",
       1,
       "positive"},
      {"MetaImage unknown element type",
       {{"v.mha", meta("DimSize = 2 2 2\nElementType = MET_QUATERNION\n")}},
       kSlice + " --out o.png",
       1,
       "MET_QUATERNION"},
      {"MetaImage CompressedDataSize past the data",
       {{"v.mha", meta(kGeometry + "CompressedData = True\nCompressedDataSize = 999\n")}},
       kSlice + " --out o.png",
       1,
       "CompressedDataSize"},
      {"MetaImage data file missing",
       {{"v.mhd", "NDims = 3\n" + kGeometry + "ElementDataFile = gone.raw\n"}},
       "slice --mesh m.vtu --volume v.mhd --plane p.json --out o.png",
       1,
       "gone.raw"},
      {"NIfTI junk",
       {{"n.nii", std::string(400, 'x')}},
       "slice --mesh m.vtu --volume n.nii --plane p.json --out o.png",
       1,
       "not a readable NIfTI"},
      {"NIfTI NaN in the sform",
       {{"n.nii", nifti(std::numeric_limits<float>::quiet_NaN())}},
       "slice --mesh m.vtu --volume n.nii --plane p.json --out o.png",
       1,
       "not finite"},
      {"NIfTI data cut short",
       {{"n.nii", nifti(1.0f, 2, 3)}},
       "slice --mesh m.vtu --volume n.nii --plane p.json --out o.png",
       1,
       "not a readable NIfTI"},
      {"volume budget", {}, "--max-memory 100 info v.mha", 1, "memory budget"},
      // Planes and probes.
      {"plane not JSON", {{"p.json", "{origin"}}, kSlice + " --out o.png", 1, "not valid JSON"},
      {"plane fractional size",
       {{"p.json", R"({"origin":[0,0,0],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1],"size":[4.5,4]})"}},
       kSlice + " --out o.png",
       1,
       "positive integers"},
      {"plane with parallel axes",
       {{"p.json", R"({"origin":[0,0,0],"u":[1,0,0],"v":[1,0,0],"spacing":[1,1],"size":[4,4]})"}},
       kSlice + " --out o.png",
       1,
       "p.json"},
      {"plane is a FIFO",
       {},
       "slice --mesh m.vtu --volume v.mha --plane fifo.json --out o.png",
       1,
       "not a regular file"},
      {"probe preset unknown",
       {{"q.json", R"({"preset":"nonesuch","centre":[0,0,0],"axis":[0,0,-1],"lateral":[1,0,0]})"}},
       "slice --mesh m.vtu --volume v.mha --probe q.json --out o.png",
       1,
       "nonesuch"},
      // Outputs: never an input, never each other, all or nothing.
      {"output is the input volume", {}, kSlice + " --out v.mha", 1, "overwrite the input"},
      {"output is the input volume by another path",
       {{"sub/", ""}},
       kSlice + " --out sub/../v.mha",
       1,
       "overwrite the input"},
      {"output is a hard link of the input", {}, kSlice + " --out hard.mha", 1, "overwrite the input"},
      {"output is a symbolic link to the input", {}, kSlice + " --out soft.mha", 1, "overwrite the input"},
      {"two outputs are one file",
       {{"a.mha", "existing"}},
       kSlice + " --out a.mha --element-ids a.mha",
       1,
       "two outputs"},
      {"mhd data file is an input",
       {{"o.raw", kPlane}},
       "slice --mesh m.vtu --volume v.mha --plane o.raw --out o.mhd",
       1,
       "overwrite the input"},
      {"output of .mhd onto an input's data",
       {{"in.mhd", "NDims = 3\n" + kGeometry + "ElementDataFile = in.raw\n"}, {"in.raw", std::string(8, '\x03')}},
       "slice --mesh m.vtu --volume in.mhd --plane p.json --out in.mhd",
       1,
       "overwrite the input"},
      {"second output is a folder",
       {{"o.png", "existing"}, {"ids.mha/", ""}},
       kSlice + " --out o.png --element-ids ids.mha",
       1,
       "folder"},
      {"output folder missing", {}, kSlice + " --out missing/o.png", 1, "does not exist"},
      {"compare plot folder missing", {}, "compare --quick --svg missing_dir/p.svg", 1, "does not exist"},
      {"compare plot is a folder", {{"plot.svg/", ""}}, "compare --quick --svg plot.svg", 1, "folder"},
      {"deform output is the mesh",
       {{"s.json", R"({"materials": [{"E": 15, "nu": 0.45}], "fixed": {"z_max": 0.0}})"}},
       "deform --mesh m.vtu --setup s.json --out m.vtu",
       1,
       "overwrite the input"},
      // Deformation.
      {"force of 1e300",
       {{"s.json",
         R"({"materials": [{"E": 15, "nu": 0.45}], "fixed": {"z_max": 0.0}, "forces": [{"nodes": [26], "f": [0, 0, 1e300]}]})"},
        {"o.vtu", "existing"}},
       "deform --mesh m.vtu --setup s.json --out o.vtu",
       1,
       "not physical|not finite|did not converge"},
      {"Young's modulus of 1e308",
       {{"s.json", R"({"materials": [{"name": "gel", "E": 1e308, "nu": 0.45}], "fixed": {"z_max": 0.0}})"}},
       "deform --mesh m.vtu --setup s.json --out o.vtu",
       1,
       "material \"gel\" has E = 1e+308 kPa; a Young's modulus needs 1e-06 kPa (1 mPa) <= E <= 1e+10 kPa"},
      {"Young's modulus overflowing its unit",
       {{"s.json", R"({"units": {"E": "MPa"}, "materials": [{"E": 1e306, "nu": 0.45}], "fixed": {"z_max": 0.0}})"}},
       "deform --mesh m.vtu --setup s.json --out o.vtu",
       1,
       "has E = inf kPa"},
      {"setup key misspelt",
       {{"s.json", R"({"materials": [{"E": 15, "nu": 0.45}], "fixd": [0]})"}},
       "deform --mesh m.vtu --setup s.json --out o.vtu",
       1,
       "\"fixd\""},
      // Meshing.
      {"box of 400^3 cells", {}, "mesh --box 10 10 10 --cells 400 400 400 --out o.vtu", 1, "memory budget"},
      {"phantom at 1e-4 mm^3", {}, "mesh --phantom --max-volume 1e-4 --out o.vtu", 1, "tetrahedra"},
      {"PLY header without end",
       {{"s.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"}},
       "mesh --surface s.ply --out o.vtu",
       1,
       "end_header"},
      {"PLY of four billion vertices",
       {{"s.ply", "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n"}},
       "mesh --surface s.ply --out o.vtu",
       1,
       "4000000000"},
      {"PLY counts beyond the file",
       {{"s.ply", kPly + "end_header\n0 0 0\n"}},
       "mesh --surface s.ply --out o.vtu",
       1,
       "more than its"},
      {"OFF counts beyond the file",
       {{"s.off", "OFF\n100000 200000 0\n0 0 0\n"}},
       "mesh --surface s.off --out o.vtu",
       1,
       "more than its"},
      {"binary STL count that lies",
       {{"s.stl", std::string(80, ' ') + std::string("\xff\xff\xff\x0f", 4) + std::string(50, '\0')}},
       "mesh --surface s.stl --out o.vtu",
       1,
       "announces"},
      {"OBJ vertex of nan",
       {{"s.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"}},
       "mesh --surface s.obj --out o.vtu",
       1,
       "s.obj: line 3: the vertex's y coordinate \"nan\" is not a finite number"},
      {"ASCII STL vertex of inf",
       {{"s.stl",
         "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 inf\nvertex 0 1 0\nendloop\n"
         "endfacet\nendsolid s\n"}},
       "mesh --surface s.stl --out o.vtu",
       1,
       "s.stl: line 5: the vertex's z coordinate \"inf\" is not a finite number"},
      {"OFF vertex of nan",
       {{"s.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 nan 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"}},
       "mesh --surface s.off --out o.vtu",
       1,
       "s.off: line 5: the vertex's y coordinate \"nan\" is not a finite number"},
      {"PLY vertex of nan",
       {{"s.ply", kPly + "end_header\n0 0 0\n1 0 0\n0 0 nan\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"}},
       "mesh --surface s.ply --out o.vtu",
       1,
       "s.ply: line 12: the vertex's z coordinate \"nan\" is not a finite number"},
      {"box of inf mm", {}, "mesh --box inf 10 10 --out o.vtu", 2, "--box: must be a finite number; got \"inf\""},
      {"nan background", {}, kSlice + " --out o.png --background nan", 2, "--background: must be a finite number"},
      {"mesh output is a folder", {{"o.vtu/", ""}}, "mesh --box 1 1 1 --out o.vtu", 1, "folder"},
      {"mesh quality below 1", {}, "mesh --phantom --quality 0.5 --out o.vtu", 1, "--quality"},
      // Scenes.
      {"scene not JSON", {{"s.json", "{\"mesh\": "}}, "run s.json", 1, "s.json"},
      {"scene mesh missing",
       {{"s.json", R"({"mesh": "gone.vtu", "volume": "v.mha"})"}},
       "run s.json",
       1,
       "gone.vtu|s.json"},
  };
}

class BadInput : public ::testing::TestWithParam<std::size_t> {};

TEST(BadInputTable, HasAtLeastSixtyCases) { EXPECT_GE(cases().size(), 60u); }

TEST_P(BadInput, FailsCleanly) {
  const Case c = cases()[GetParam()];
  SCOPED_TRACE(c.name);
  const auto dir = testing::scratch_dir(fmt::format("bad_input_{:02}", GetParam()));
  // The valid inputs every case starts from; a case's own files replace them.
  UnstructuredGrid grid = to_unstructured_grid(structured_hex_mesh({2, 2, 2}, Vec3(2, 2, 2), Vec3(0, 0, 0)));
  grid.point_data["displacement"] = DataArray{3, std::vector<double>(3 * grid.points.size(), 0.0)};
  write_vtu(dir / "m.vtu", grid);
  write_metaimage(dir / "v.mha", Volume(VolumeGeometry{{4, 4, 4}}, std::vector<std::uint8_t>(64, 7), "v"));
  write_file_atomically(dir / "p.json", kPlane);
  for (const auto& [name, content] : c.files) {  // a name ending in '/' is a folder
    std::filesystem::remove_all(dir / (name.back() == '/' ? name.substr(0, name.size() - 1) : name));
    std::filesystem::create_directories((dir / name).parent_path());
    if (name.back() != '/') write_file_atomically(dir / name, content);
  }
  std::filesystem::create_hard_link(dir / "v.mha", dir / "hard.mha");
  std::filesystem::create_symlink("v.mha", dir / "soft.mha");
  std::filesystem::create_symlink("/dev/zero", dir / "zero.vtu");
  ASSERT_EQ(::mkfifo((dir / "fifo.json").c_str(), 0600), 0);

  std::map<std::filesystem::path, std::string> before;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !e.is_symlink() && e.path().filename() != "fifo.json")
      before[e.path()] = read_file(e.path());
  std::vector<std::filesystem::path> listed_before;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) listed_before.push_back(e.path());

  const Result r = run_cli(c.arguments, dir);
  EXPECT_EQ(r.status, c.status) << r.err;
  const std::string prefix = "warpslice: error: ";
  // Progress notices may come first; the error is the last line, and the only one.
  ASSERT_FALSE(r.err.empty() || r.err.back() != '\n') << r.err;
  const auto last_line = r.err.rfind('\n', r.err.size() - 2);
  const std::string error = last_line == std::string::npos ? r.err : r.err.substr(last_line + 1);
  EXPECT_EQ(error.rfind(prefix, 0), 0u) << r.err;
  std::size_t error_lines = 0;
  for (auto p = r.err.find(prefix); p != std::string::npos; p = r.err.find(prefix, p + 1)) ++error_lines;
  EXPECT_EQ(error_lines, 1u) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << "an escape byte reached the terminal";
  bool mentioned = false;
  std::size_t at = 0;
  while (at <= c.mentions.size()) {
    const auto bar = std::min(c.mentions.find('|', at), c.mentions.size());
    mentioned = mentioned || r.err.find(c.mentions.substr(at, bar - at)) != std::string::npos;
    at = bar + 1;
  }
  EXPECT_TRUE(mentioned) << "expected \"" << c.mentions << "\" in: " << r.err;

  std::vector<std::filesystem::path> listed_after;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) listed_after.push_back(e.path());
  std::sort(listed_before.begin(), listed_before.end());
  std::sort(listed_after.begin(), listed_after.end());
  EXPECT_EQ(listed_after, listed_before) << "files appeared or vanished";
  for (const auto& [path, content] : before)
    if (std::filesystem::exists(path)) {
      EXPECT_EQ(read_file(path), content) << path << " changed";
    }
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, ::testing::Range(std::size_t{0}, cases().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& param) {
                           std::string name = fmt::format("{:02}_{}", param.param, cases()[param.param].name);
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace warpslice
