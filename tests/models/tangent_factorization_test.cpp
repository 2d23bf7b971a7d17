// The reused factorization with extra constraints against a dense solve of the reduced system.
#include "tangent_factorization.hpp"

#include <iostream>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/SparseCholesky>

#include "test_meshes.hpp"
#include "warpslice/elements/tet4.hpp"

namespace warpslice::models_detail {
namespace {

SparseMatrix box_stiffness(const Mesh& mesh) {
  StiffnessAssembly assembly(mesh);
  const auto x = mesh.rest_nodes();
  assembly.assemble([&](std::size_t e) {
    const auto& t = mesh.tets()[e];
    return Eigen::Matrix<double, 12, 12>(Tet4::linear_elastic_stiffness(x[t[0]], x[t[1]], x[t[2]], x[t[3]], 20.0, 5.0));
  });
  return assembly.matrix();
}

// x_c = 0, K_ff x_f = r_f by a dense solve.
Eigen::VectorXd reference_solve(const SparseMatrix& lower, const std::vector<bool>& constrained,
                                const Eigen::VectorXd& r) {
  const SparseMatrix full = lower.selfadjointView<Eigen::Lower>();
  const Eigen::MatrixXd k(full);
  std::vector<Eigen::Index> free;
  for (std::size_t d = 0; d < constrained.size(); ++d)
    if (!constrained[d]) free.push_back(static_cast<Eigen::Index>(d));
  const Eigen::VectorXd xf = k(free, free).ldlt().solve(r(free));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(r.size());
  x(free) = xf;
  return x;
}

TEST(TangentFactorization, SolvesGrowingConstraintSetsWithoutRefactoring) {
  const Mesh mesh = testing::box_mesh(3, 3, 3, 1.0, Vec3::Zero(), 0.2, 3);
  const SparseMatrix k = box_stiffness(mesh);
  const auto n = static_cast<std::size_t>(k.rows());
  std::vector<bool> constrained(n, false);
  for (std::size_t node = 0; node < mesh.num_nodes(); ++node)
    if (mesh.rest_nodes()[node].z() == 0.0)
      for (int a = 0; a < 3; ++a) constrained[3 * node + a] = true;
  // Not by time: on a loaded machine (two suites at once, under ASan) four columns could measure
  // slower than the first factorization, and solve() would rightly ask for a new one.
  TangentFactorization tangent(RefactorChoice::NeverForTime);
  ASSERT_TRUE(tangent.factor(k, constrained));
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  const Eigen::VectorXd r = Eigen::VectorXd::Random(static_cast<Eigen::Index>(n));
  for (int round = 0; round < 6; ++round) {
    for (int extra = 0; extra < 4; ++extra) constrained[pick(rng)] = true;
    Eigen::VectorXd x;
    ASSERT_TRUE(tangent.solve(r, constrained, x));
    const Eigen::VectorXd reference = reference_solve(k, constrained, r);
    EXPECT_LT((x - reference).cwiseAbs().maxCoeff(), 1e-10 * reference.cwiseAbs().maxCoeff()) << "round " << round;
  }
  EXPECT_EQ(tangent.factorizations(), 1);
  // Freeing a component of the base needs a new factorization: the solve says so.
  constrained[0] = constrained[1] = constrained[2] = false;
  Eigen::VectorXd x;
  EXPECT_FALSE(tangent.solve(r, constrained, x));
}

TEST(TangentFactorization, RejectsASingularFreeBlock) {
  const Mesh mesh = testing::box_mesh(2, 2, 2);
  TangentFactorization tangent;
  EXPECT_FALSE(tangent.factor(box_stiffness(mesh), std::vector<bool>(3 * mesh.num_nodes(), false)));
  Eigen::VectorXd x;
  EXPECT_FALSE(tangent.solve(Eigen::VectorXd::Ones(static_cast<Eigen::Index>(3 * mesh.num_nodes())),
                             std::vector<bool>(3 * mesh.num_nodes(), false), x));
}

// Above SparseCholesky::kSupernodalNonzeros the supernodal path (when built) must give the simplicial
// answer and apply the same pivot test.
TEST(SparseCholesky, LargeSystemsSolveAsTheSimplicialFactorizationAndRejectFloatingBodies) {
  const Mesh mesh = testing::box_mesh(13, 13, 13, 1.0, Vec3::Zero(), 0.2, 9);
  const SparseMatrix k = box_stiffness(mesh);
  ASSERT_GE(k.nonZeros(), SparseCholesky::kSupernodalNonzeros);
  std::vector<bool> bottom(static_cast<std::size_t>(k.rows()), false);
  for (std::size_t node = 0; node < mesh.num_nodes(); ++node)
    if (mesh.rest_nodes()[node].z() == 0.0)
      for (int a = 0; a < 3; ++a) bottom[3 * node + a] = true;
  SparseMatrix held = k;
  for (Eigen::Index col = 0; col < held.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(held, col); it; ++it)
      if (bottom[it.row()] || bottom[col]) it.valueRef() = it.row() == col ? 1.0 : 0.0;
  const Eigen::VectorXd b = Eigen::VectorXd::Random(k.rows());
  SparseCholesky cholesky;
  ASSERT_TRUE(cholesky.factor(held));
  const Eigen::VectorXd x = cholesky.solve(b);
  const Eigen::VectorXd reference = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower>(held).solve(b);
  EXPECT_LT((x - reference).cwiseAbs().maxCoeff(), 1e-10 * reference.cwiseAbs().maxCoeff());
  const Eigen::MatrixXd many = cholesky.solve(Eigen::MatrixXd(b.replicate(1, 3)));
  EXPECT_LT((many.col(2) - reference).cwiseAbs().maxCoeff(), 1e-10 * reference.cwiseAbs().maxCoeff());
  SparseCholesky floating;
  EXPECT_FALSE(floating.factor(k));
  std::cout << "supernodal factorization in this build: " << (SparseCholesky::has_supernodal() ? "yes" : "no") << "\n";
}

}  // namespace
}  // namespace warpslice::models_detail
