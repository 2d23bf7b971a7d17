#include "warpslice/meshing/voxel_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "warpslice/core/error.hpp"
#include "warpslice/elements/hex8.hpp"

namespace warpslice {

Mesh hex_mesh_from_labels(const Volume& labels, const VoxelMeshOptions& options, const std::string& source,
                          const std::function<void(double)>& progress) {
  const VolumeGeometry& g = labels.geometry();
  const int b = options.block;
  if (b < 1) throw InputError(fmt::format("{}: the block size must be at least 1 voxel, got {}", source, b));
  const std::int64_t nx = (g.size[0] + b - 1) / b, ny = (g.size[1] + b - 1) / b, nz = (g.size[2] + b - 1) / b;
  auto wanted = [&](std::int32_t label) {
    if (label == options.background) return false;
    return options.labels.empty() ||
           std::find(options.labels.begin(), options.labels.end(), label) != options.labels.end();
  };
  // The label of each block: its most frequent wanted label.
  std::vector<std::int32_t> block_label(static_cast<std::size_t>(nx * ny * nz), options.background);
  for (std::int64_t k = 0; k < nz; ++k) {
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        std::map<std::int32_t, int> counts;
        for (std::int64_t c = k * b; c < std::min<std::int64_t>((k + 1) * b, g.size[2]); ++c)
          for (std::int64_t r = j * b; r < std::min<std::int64_t>((j + 1) * b, g.size[1]); ++r)
            for (std::int64_t q = i * b; q < std::min<std::int64_t>((i + 1) * b, g.size[0]); ++q) {
              const float v = labels.value(q, r, c);
              if (!(std::abs(v - std::round(v)) == 0.0f) || std::abs(v) > 2e9f)
                throw InputError(
                    fmt::format("{}: voxel ({}, {}, {}) holds {}, not an integer label", source, q, r, c, v));
              const auto label = static_cast<std::int32_t>(std::lround(v));
              if (wanted(label)) ++counts[label];
            }
        int best = 0;
        for (const auto& [label, count] : counts)
          if (count > best) best = count, block_label[static_cast<std::size_t>(i + nx * (j + ny * k))] = label;
      }
    if (progress) progress(0.8 * double(k + 1) / double(nz));
  }
  // Past this the face sort alone needs several GiB: a coarser block is the way.
  constexpr std::int64_t kMaxElements = 20'000'000;
  const auto meshed =
      std::count_if(block_label.begin(), block_label.end(), [&](std::int32_t l) { return l != options.background; });
  if (meshed > kMaxElements)
    throw InputError(
        fmt::format("{}: {} labelled blocks would make as many hexahedra, more than {}; use a larger "
                    "block (--block)",
                    source, meshed, kMaxElements));
  // Corners of block (i, j, k) are at voxel-index positions (i b - 1/2, ...), clamped to the grid.
  std::vector<std::int32_t> node_of(static_cast<std::size_t>((nx + 1) * (ny + 1) * (nz + 1)), -1);
  std::vector<Vec3> nodes;
  std::vector<std::int32_t> connectivity, element_labels;
  auto corner = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    std::int32_t& id = node_of[static_cast<std::size_t>(i + (nx + 1) * (j + (ny + 1) * k))];
    if (id < 0) {
      const Vec3 index(std::min<double>(double(i * b), double(g.size[0])) - 0.5,
                       std::min<double>(double(j * b), double(g.size[1])) - 0.5,
                       std::min<double>(double(k * b), double(g.size[2])) - 0.5);
      id = static_cast<std::int32_t>(nodes.size());
      nodes.push_back(g.world_from_index(index));
    }
    return id;
  };
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::int32_t label = block_label[static_cast<std::size_t>(i + nx * (j + ny * k))];
        if (label == options.background) continue;
        for (const auto& c : Hex8::kCorners) connectivity.push_back(corner(i + c[0], j + c[1], k + c[2]));
        element_labels.push_back(label);
      }
  if (element_labels.empty())
    throw InputError(
        fmt::format("{}: no voxel carries a label to mesh (background {}{})", source, options.background,
                    options.labels.empty() ? "" : fmt::format(", labels {}", fmt::join(options.labels, " "))));
  if (progress) progress(0.9);
  Mesh mesh(std::move(nodes), ElementType::Hex8, std::move(connectivity), source);
  mesh.set_labels(std::move(element_labels), source);
  if (progress) progress(1.0);
  return mesh;
}

}  // namespace warpslice
