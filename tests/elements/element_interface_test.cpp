// Tet4, Tet10, Hex8, Wedge6 and Pyr5 through the one element interface: tables, shape functions, quadrature,
// inverse maps (against the forward map and a bracketing search), stiffness (rigid modes, the
// exact energy of affine fields, and an assembled patch test on distorted elements).
#include <concepts>
#include <iostream>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/pyr5.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/elements/wedge6.hpp"

namespace warpslice {
namespace {

using Vec3 = Eigen::Vector3d;

// Reference coordinates of every node.
template <class Element>
std::vector<Vec3> reference_nodes();
template <>
std::vector<Vec3> reference_nodes<Hex8>() {
  std::vector<Vec3> nodes;
  for (const auto& c : Hex8::kCorners) nodes.emplace_back(c[0], c[1], c[2]);
  return nodes;
}
template <>
std::vector<Vec3> reference_nodes<Wedge6>() {
  std::vector<Vec3> nodes;
  for (const auto& c : Wedge6::kCorners) nodes.emplace_back(c[0], c[1], c[2]);
  return nodes;
}
template <>
std::vector<Vec3> reference_nodes<Pyr5>() {
  std::vector<Vec3> nodes;
  for (const auto& c : Pyr5::kCorners) nodes.emplace_back(c[0], c[1], c[2]);
  return nodes;
}
template <>
std::vector<Vec3> reference_nodes<Tet4>() {
  return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
}
template <>
std::vector<Vec3> reference_nodes<Tet10>() {
  std::vector<Vec3> nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& e : Tet10::kEdges) nodes.push_back(0.5 * (nodes[e[0]] + nodes[e[1]]));
  return nodes;
}

// A pyramid's points keep clear of its apex, where (r, s) lose their meaning.
template <class Element>
Vec3 random_inside(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (;;) {
    const Vec3 xi(u(rng), u(rng), u(rng));
    if constexpr (requires { Element::kApex; })
      if (xi.z() > 0.99) continue;
    if (Element::contains(xi)) return xi;
  }
}

// The reference element mapped by a random affine map plus random node jitter of `distortion`
// (relative to the element size); for Tet10 the jitter bends the edges.
template <class Element>
ElementNodes<Element> distorted_element(std::mt19937_64& rng, double distortion) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d a = 4.0 * Eigen::Matrix3d::Identity();
  for (int k = 0; k < 9; ++k) a(k / 3, k % 3) += 0.8 * u(rng);
  const Vec3 shift(10 * u(rng), 10 * u(rng), 10 * u(rng));
  const auto reference = reference_nodes<Element>();
  ElementNodes<Element> x;
  for (int k = 0; k < Element::kNumNodes; ++k)
    x[k] = a * reference[k] + shift + 4.0 * distortion * Vec3(u(rng), u(rng), u(rng));
  return x;
}

template <class Element>
class ElementInterface : public ::testing::Test {};
using ElementTypes = ::testing::Types<Tet4, Tet10, Hex8, Wedge6, Pyr5>;
TYPED_TEST_SUITE(ElementInterface, ElementTypes);

TYPED_TEST(ElementInterface, FaceTablesCloseOutwardCyclesOverEveryEdgeTwice) {
  using E = TypeParam;
  std::vector<int> uses(E::kNumEdges, 0);
  Vec3 corners[8];
  for (int k = 0; k < E::kNumCorners; ++k) corners[k] = Vec3(E::kCorners[k][0], E::kCorners[k][1], E::kCorners[k][2]);
  Vec3 centre = Vec3::Zero();
  for (int k = 0; k < E::kNumCorners; ++k) centre += corners[k] / E::kNumCorners;
  for (int f = 0; f < E::kNumFaces; ++f) {
    const auto& face = E::kFaces[f];
    const int size = E::kFaceSizes[f];
    for (int i = 0; i < size; ++i) {
      const int a = face[i], b = face[(i + 1) % size];
      bool found = false;
      for (int k = 0; k < size; ++k) {
        const auto& e = E::kEdges[E::kFaceEdges[f][k]];
        found = found || (e[0] == a && e[1] == b) || (e[0] == b && e[1] == a);
      }
      EXPECT_TRUE(found) << "face " << f << " side " << a << "-" << b;
    }
    for (int k = 0; k < size; ++k) ++uses[E::kFaceEdges[f][k]];
    const Vec3 normal = (corners[face[1]] - corners[face[0]]).cross(corners[face[2]] - corners[face[1]]);
    EXPECT_GT(normal.dot(corners[face[0]] - centre), 0.0) << "face " << f << " points inwards";
  }
  for (int e = 0; e < E::kNumEdges; ++e) EXPECT_EQ(uses[e], 2) << "edge " << e;
}

TYPED_TEST(ElementInterface, ShapeFunctionsInterpolateTheNodesAndGradientsMatchDifferences) {
  using E = TypeParam;
  const auto nodes = reference_nodes<E>();
  for (int k = 0; k < E::kNumNodes; ++k) {
    const auto n = E::shape_functions(nodes[k]);
    for (int l = 0; l < E::kNumNodes; ++l) EXPECT_NEAR(n[l], k == l ? 1.0 : 0.0, 1e-15);
  }
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 xi = random_inside<E>(rng);
    EXPECT_NEAR(E::shape_functions(xi).sum(), 1.0, 1e-14);
    const auto g = E::shape_gradients(xi);
    const double h = 1e-6;
    for (int d = 0; d < 3; ++d) {
      Vec3 step = Vec3::Zero();
      step[d] = h;
      const auto fd = ((E::shape_functions(xi + step) - E::shape_functions(xi - step)) / (2 * h)).eval();
      for (int k = 0; k < E::kNumNodes; ++k) EXPECT_NEAR(g(k, d), fd[k], 1e-8);
    }
  }
}

TEST(ElementQuadrature, RulesIntegrateTheirDegreeExactly) {
  // Hex8, 2 x 2 x 2 Gauss: exact to degree 3 per variable; int r^3 s^2 t = 1/4 * 1/3 * 1/2.
  double hex = 0.0;
  for (const QuadraturePoint& q : Hex8::quadrature())
    hex += q.weight * std::pow(q.xi.x(), 3) * q.xi.y() * q.xi.y() * q.xi.z();
  EXPECT_NEAR(hex, 1.0 / 24.0, 1e-15);
  // Tet10, degree 3 over the unit tet: int x^2 = 1/60, int x y = 1/120, int x y z = 1/720, int 1 = 1/6.
  double xx = 0.0, xy = 0.0, xyz = 0.0, x3 = 0.0, one = 0.0;
  for (const QuadraturePoint& q : Tet10::quadrature()) {
    xx += q.weight * q.xi.x() * q.xi.x(), xy += q.weight * q.xi.x() * q.xi.y(), one += q.weight;
    xyz += q.weight * q.xi.prod(), x3 += q.weight * std::pow(q.xi.z(), 3);
  }
  EXPECT_NEAR(xyz, 1.0 / 720.0, 1e-15);
  EXPECT_NEAR(x3, 1.0 / 120.0, 1e-15);
  EXPECT_NEAR(xx, 1.0 / 60.0, 1e-15);
  EXPECT_NEAR(xy, 1.0 / 120.0, 1e-15);
  EXPECT_NEAR(one, 1.0 / 6.0, 1e-15);
  // Wedge6, triangle degree 2 times Gauss degree 3: int r^2 t^3 = 1/12 * 1/4, int r s = 1/24 * 1.
  double r2t3 = 0.0, rs = 0.0, prism = 0.0;
  for (const QuadraturePoint& q : Wedge6::quadrature()) {
    r2t3 += q.weight * q.xi.x() * q.xi.x() * std::pow(q.xi.z(), 3), rs += q.weight * q.xi.x() * q.xi.y();
    prism += q.weight;
  }
  EXPECT_NEAR(r2t3, 1.0 / 48.0, 1e-15);
  EXPECT_NEAR(rs, 1.0 / 24.0, 1e-15);
  EXPECT_NEAR(prism, Wedge6::kReferenceVolume, 1e-15);
  // Pyr5 integrates on the cube it collapses, as Hex8.
  double pyramid = 0.0;
  for (const QuadraturePoint& q : Pyr5::quadrature())
    pyramid += q.weight * std::pow(q.xi.x(), 3) * q.xi.y() * q.xi.y() * q.xi.z();
  EXPECT_NEAR(pyramid, 1.0 / 24.0, 1e-15);
}

// Undeforming: for points mapped from known reference coordinates, Newton from the centroid
// recovers them; the iteration counts are printed for docs/benchmarks.md.
TYPED_TEST(ElementInterface, InverseMapRecoversReferenceCoordinatesUnderMildAndStrongDistortion) {
  using E = TypeParam;
  std::mt19937_64 rng(17);
  for (double distortion : {0.05, 0.2}) {
    int worst = 0, bracketed = 0;
    long total = 0, count = 0;
    for (int element = 0; element < 40; ++element) {
      const auto x = distorted_element<E>(rng, distortion);
      bool positive = true;
      for (int s = 0; s < 1000; ++s) positive = positive && map_jacobian<E>(x, random_inside<E>(rng)).determinant() > 0;
      if (!positive) continue;  // folded inside: the map is not one-to-one, the question has two answers
      for (int s = 0; s < 25; ++s) {
        const Vec3 xi = random_inside<E>(rng);
        const InverseMapResult r = inverse_map<E>(x, map_point<E>(x, xi), E::centroid());
        ASSERT_TRUE(r.converged) << "distortion " << distortion;
        EXPECT_LT((r.xi - xi).cwiseAbs().maxCoeff(), 1e-10);
        worst = std::max(worst, r.iterations), total += r.iterations, ++count, bracketed += r.bracketed;
      }
    }
    ASSERT_GT(count, 250);  // strongly curved 10-node tets fold inside more often than not
    std::cout << "inverse map, distortion " << distortion << ": Newton iterations mean "
              << double(total) / double(count) << ", max " << worst << ", bracketed " << bracketed << " of " << count
              << "\n";
  }
}

TEST(ElementInverseMap, BracketingFindsWhatNewtonIsNotAllowedToAndRejectsPointsOutside) {
  std::mt19937_64 rng(23);
  InverseMapOptions no_newton;
  no_newton.max_iterations = 0;
  for (int element = 0; element < 20; ++element) {
    const auto x = distorted_element<Hex8>(rng, 0.1);
    const Vec3 xi = random_inside<Hex8>(rng);
    const InverseMapResult r = inverse_map<Hex8>(x, map_point<Hex8>(x, xi), Hex8::centroid(), no_newton);
    // With no Newton iterations allowed, only the bracketing's box can say where the point is.
    ASSERT_FALSE(r.converged && !r.bracketed);
    if (r.converged) {
      EXPECT_LT((r.xi - xi).cwiseAbs().maxCoeff(), 1e-4);
    }
    // With Newton allowed after the bracket, the answer is exact.
    InverseMapOptions options;
    const InverseMapResult exact = inverse_map<Hex8>(x, map_point<Hex8>(x, xi), Vec3(5, -5, 5), options);
    ASSERT_TRUE(exact.converged);
    EXPECT_LT((exact.xi - xi).cwiseAbs().maxCoeff(), 1e-10);
  }
  // Far outside the element: nothing converges inside it.
  const auto x = distorted_element<Hex8>(rng, 0.1);
  const InverseMapResult far = inverse_map<Hex8>(x, x[0] + Vec3(100, 100, 100), Hex8::centroid());
  EXPECT_FALSE(far.converged && Hex8::contains(far.xi, 1e-9));
}

template <class E>
Eigen::VectorXd flatten_field(const ElementNodes<E>& x, const std::function<Vec3(const Vec3&)>& field) {
  Eigen::VectorXd u(3 * E::kNumNodes);
  for (int k = 0; k < E::kNumNodes; ++k) u.segment<3>(3 * k) = field(x[k]);
  return u;
}

TYPED_TEST(ElementInterface, StiffnessHasRigidModesAndTheExactEnergyOfAffineFields) {
  using E = TypeParam;
  std::mt19937_64 rng(29);
  const double lambda = 30.0, mu = 7.0;
  for (auto integration : {VolumetricIntegration::Full, VolumetricIntegration::MeanDilatation}) {
    for (int trial = 0; trial < 10; ++trial) {
      const auto x = distorted_element<E>(rng, E::kNumNodes == 4 ? 0.0 : 0.05);
      bool valid = false;
      const auto k = linear_elastic_stiffness<E>(x, lambda, mu, integration, &valid);
      ASSERT_TRUE(valid);
      EXPECT_LT((k - k.transpose()).cwiseAbs().maxCoeff(), 1e-12 * k.cwiseAbs().maxCoeff());
      const Vec3 w(0.3, -0.2, 0.5), c(1, 2, 3);
      const auto rigid = flatten_field<E>(x, [&](const Vec3& p) { return Vec3(w.cross(p) + c); });
      EXPECT_LT((k * rigid).cwiseAbs().maxCoeff(), 1e-11 * k.cwiseAbs().maxCoeff() * rigid.cwiseAbs().maxCoeff());
      // Affine u = G p: constant strain e = sym(G), energy V (lambda/2 tr(e)^2 + mu e:e).
      Eigen::Matrix3d g;
      g << 0.01, 0.02, -0.03, 0.005, -0.01, 0.0, 0.02, 0.01, 0.015;
      const auto affine = flatten_field<E>(x, [&](const Vec3& p) { return Vec3(g * p); });
      const Eigen::Matrix3d e = 0.5 * (g + g.transpose());
      // Constant strain: B-bar's mean dilatation is the dilatation, so both give this energy.
      double volume = 0.0;
      for (const QuadraturePoint& q : E::quadrature()) volume += q.weight * map_jacobian<E>(x, q.xi).determinant();
      const double energy = volume * (0.5 * lambda * e.trace() * e.trace() + mu * (e.array() * e.array()).sum());
      EXPECT_NEAR(0.5 * affine.dot(k * affine), energy, 1e-11 * energy);
    }
  }
  if constexpr (E::kNumNodes == 4) {
    const auto x = distorted_element<E>(rng, 0.0);
    const auto generic = linear_elastic_stiffness<E>(x, lambda, mu);
    EXPECT_LT((generic - Tet4::linear_elastic_stiffness(x[0], x[1], x[2], x[3], lambda, mu)).cwiseAbs().maxCoeff(),
              1e-12 * generic.cwiseAbs().maxCoeff());
  }
}

// Patch test: a 2 x 2 x 2 block of hexahedra (or of them split into wedges, pyramids or Kuhn's
// 10-node tets) with its interior nodes moved off the grid; affine boundary data must give the
// affine field inside, exactly.
template <class E>
void assembled_patch_test(VolumetricIntegration integration) {
  std::map<std::array<int, 3>, int> ids;  // nodes on the half-step grid
  std::vector<Vec3> nodes;
  auto node = [&](std::array<int, 3> g) {
    auto [it, added] = ids.emplace(g, static_cast<int>(nodes.size()));
    if (added) nodes.emplace_back(0.5 * g[0], 0.5 * g[1], 0.5 * g[2]);
    return it->second;
  };
  std::vector<std::vector<int>> elements;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int l = 0; l < 2; ++l) {
        auto corner = [&](int c) {
          return std::array<int, 3>{2 * (i + (c & 1)), 2 * (j + ((c >> 1) & 1)), 2 * (l + ((c >> 2) & 1))};
        };
        std::vector<int> hex;
        for (const auto& c : Hex8::kCorners) hex.push_back(node(corner(c[0] + 2 * c[1] + 4 * c[2])));
        if constexpr (std::same_as<E, Hex8>) {
          elements.push_back(hex);
        } else if constexpr (std::same_as<E, Wedge6>) {
          // As wedge_mesh splits a hexahedron: along the diagonals from corners 0 and 4.
          elements.push_back({hex[0], hex[2], hex[1], hex[4], hex[6], hex[5]});
          elements.push_back({hex[0], hex[3], hex[2], hex[4], hex[7], hex[6]});
        } else if constexpr (std::same_as<E, Pyr5>) {
          // As pyramid_mesh splits it: a pyramid on each face, its apex at the cell's centre.
          const int apex = node({2 * i + 1, 2 * j + 1, 2 * l + 1});
          for (const auto& f : Hex8::kFaces) elements.push_back({hex[f[3]], hex[f[2]], hex[f[1]], hex[f[0]], apex});
        } else {
          // Kuhn: six tets around the diagonal from corner 0 to corner 7.
          const int paths[6][2] = {{1, 3}, {1, 5}, {2, 3}, {2, 6}, {4, 5}, {4, 6}};
          for (const auto& path : paths) {
            std::array<std::array<int, 3>, 4> c = {corner(0), corner(path[0]), corner(path[1]), corner(7)};
            Vec3 p[4];
            for (int k = 0; k < 4; ++k) p[k] = Vec3(c[k][0], c[k][1], c[k][2]);
            if ((p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]) < 0) std::swap(c[1], c[2]);
            std::vector<int> tet;
            for (int k = 0; k < 4; ++k) tet.push_back(node(c[k]));
            for (const auto& e : Tet10::kEdges)
              tet.push_back(
                  node({(c[e[0]][0] + c[e[1]][0]) / 2, (c[e[0]][1] + c[e[1]][1]) / 2, (c[e[0]][2] + c[e[1]][2]) / 2}));
            elements.push_back(tet);
          }
        }
      }
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  std::vector<bool> boundary(nodes.size());
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const Vec3& p = nodes[n];
    boundary[n] = (p.array() == 0.0).any() || (p.array() == 2.0).any();
    if (!boundary[n]) nodes[n] += Vec3(u(rng), u(rng), u(rng));
  }
  const auto dofs = static_cast<Eigen::Index>(3 * nodes.size());
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(dofs, dofs);
  for (const auto& element : elements) {
    ElementNodes<E> x;
    for (int a = 0; a < E::kNumNodes; ++a) x[a] = nodes[element[a]];
    bool valid = false;
    const auto ke = linear_elastic_stiffness<E>(x, 40.0, 8.0, integration, &valid);
    ASSERT_TRUE(valid);
    for (int a = 0; a < E::kNumNodes; ++a)
      for (int b = 0; b < E::kNumNodes; ++b)
        k.block<3, 3>(3 * element[a], 3 * element[b]) += ke.template block<3, 3>(3 * a, 3 * b);
  }
  Eigen::Matrix3d g;
  g << 0.02, -0.01, 0.005, 0.003, -0.015, 0.01, 0.0, 0.004, 0.025;
  Eigen::VectorXd exact(dofs);
  for (std::size_t n = 0; n < nodes.size(); ++n) exact.segment<3>(3 * n) = g * nodes[n] + Vec3(0.1, -0.2, 0.05);
  std::vector<Eigen::Index> free, fixed;
  for (std::size_t n = 0; n < nodes.size(); ++n)
    for (int a = 0; a < 3; ++a) (boundary[n] ? fixed : free).push_back(static_cast<Eigen::Index>(3 * n + a));
  ASSERT_FALSE(free.empty());
  const Eigen::VectorXd rhs = -k(free, fixed) * exact(fixed);
  const Eigen::VectorXd solved = k(free, free).ldlt().solve(rhs);
  EXPECT_LT((solved - exact(free)).cwiseAbs().maxCoeff(), 1e-10 * g.norm());
}

TEST(ElementPatchTest, HexahedraWedgesPyramidsAndTenNodeTetsReproduceAffineFieldsExactly) {
  assembled_patch_test<Hex8>(VolumetricIntegration::Full);
  assembled_patch_test<Hex8>(VolumetricIntegration::MeanDilatation);
  assembled_patch_test<Wedge6>(VolumetricIntegration::Full);
  assembled_patch_test<Wedge6>(VolumetricIntegration::MeanDilatation);
  assembled_patch_test<Pyr5>(VolumetricIntegration::Full);
  assembled_patch_test<Pyr5>(VolumetricIntegration::MeanDilatation);
  assembled_patch_test<Tet10>(VolumetricIntegration::Full);
}

}  // namespace
}  // namespace warpslice
