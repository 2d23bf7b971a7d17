#pragma once
// Isotropic linear-elastic materials. Units: E in kPa (= mN / mm^2, consistent with mm and mN).
#include <cstdint>
#include <string>
#include <vector>

#include "warpslice/core/mesh.hpp"

namespace warpslice {

/// The Young's moduli a material may have, in kPa: 1 mPa to 10 TPa.
inline constexpr double kMinYoungsModulus = 1e-6;
inline constexpr double kMaxYoungsModulus = 1e10;

struct Material {
  std::string name;
  double youngs_modulus = 15.0;  ///< kPa
  double poisson_ratio = 0.45;
  double lambda() const { return youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio)); }
  double mu() const { return youngs_modulus / (2 * (1 + poisson_ratio)); }
};

/// Which material each element is made of.
struct MaterialMap {
  std::vector<Material> materials;
  std::vector<std::int32_t> element_material;  ///< index into materials, one per element

  /// Every element made of `material`.
  static MaterialMap uniform(const Mesh& mesh, const Material& material);
  /// Throws InputError naming `source` unless sizes match, indices are valid, each E lies in
  /// [kMinYoungsModulus, kMaxYoungsModulus] and each nu in (-1, 0.5).
  void validate(const Mesh& mesh, const std::string& source) const;
  const Material& of(std::size_t element) const { return materials[element_material[element]]; }
};

}  // namespace warpslice
