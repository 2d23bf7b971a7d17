#include "warpslice/models/mass_spring.hpp"

#include <tuple>

#include <fmt/format.h>

#include "newton.hpp"
#include "spring_cells.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/elements/element_registry.hpp"

namespace warpslice {

using namespace models_detail;

struct MassSpring::Impl {
  struct Spring {
    std::int32_t a, b;
    double rest_length, stiffness;
  };
  const Mesh& mesh;
  std::vector<Spring> springs;
  SparseMatrix hessian;                             // lower triangle over 3N
  std::vector<std::array<std::int32_t, 36>> slots;  // per spring, blocks (aa, ab, ba, bb): value index or -1
  NewtonSolver<Impl> solver;
  Loads loads;
  Eigen::VectorXd last_u;

  Impl(const Mesh& m, const MaterialMap& materials, NewtonOptions options)
      : mesh(m),
        springs(spring_network(m, materials)),
        solver(options, force_floor(m, stiffest(springs))),
        loads(m.num_nodes()) {
    // The Hessian's pattern: one 3 x 3 block per spring end pair, and every diagonal.
    const auto n = static_cast<Eigen::Index>(3 * m.num_nodes());
    std::vector<Eigen::Triplet<double>> entries;
    for (Eigen::Index d = 0; d < n; ++d) entries.emplace_back(d, d, 0.0);
    for (const Spring& s : springs)
      for_each_entry(s, [&](int, Eigen::Index row, Eigen::Index col) {
        if (row >= col) entries.emplace_back(row, col, 0.0);
      });
    hessian.resize(n, n);
    hessian.setFromTriplets(entries.begin(), entries.end());
    hessian.makeCompressed();
    slots.resize(springs.size());
    for (std::size_t k = 0; k < springs.size(); ++k)
      for_each_entry(springs[k], [&](int slot, Eigen::Index row, Eigen::Index col) {
        const int* inner = hessian.innerIndexPtr();
        const int* outer = hessian.outerIndexPtr();
        slots[k][slot] =
            row < col
                ? -1
                : static_cast<std::int32_t>(std::lower_bound(inner + outer[col], inner + outer[col + 1], row) - inner);
      });
    last_u = Eigen::VectorXd::Zero(n);
  }

  // Springs on the edges of the element's linear sub-tets (spring_cells.hpp), each with
  // k = sum over the sub-tets around it of w E V / L0^2.
  static std::vector<Spring> spring_network(const Mesh& m, const MaterialMap& materials) {
    materials.validate(m, "materials");
    const auto x = m.rest_nodes();
    std::vector<Spring> pieces;
    for (std::size_t e = 0; e < m.num_elements(); ++e)
      visit_element(m.element_type(e),
                    [&](auto element) { add_springs_of<decltype(element)>(m, e, materials, pieces); });
    return merge(x, std::move(pieces));
  }

  template <class Element>
  static void add_springs_of(const Mesh& m, std::size_t e, const MaterialMap& materials, std::vector<Spring>& pieces) {
    const auto x = m.rest_nodes();
    const auto nodes = m.element_nodes(e);
    for (const auto& local : SpringCells<Element>::kTets) {
      const std::array<std::int32_t, 4> t{nodes[local[0]], nodes[local[1]], nodes[local[2]], nodes[local[3]]};
      const double ev = SpringCells<Element>::kWeight * materials.of(e).youngs_modulus *
                        std::abs(Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]])) / 6.0;
      for (const auto& edge : Tet4::kEdges)
        pieces.push_back({std::min(t[edge[0]], t[edge[1]]), std::max(t[edge[0]], t[edge[1]]), 0.0, ev});
    }
  }

  // One spring per node pair, its stiffness the sum of its pieces'.
  static std::vector<Spring> merge(std::span<const Vec3> x, std::vector<Spring> pieces) {
    std::sort(pieces.begin(), pieces.end(),
              [](const Spring& p, const Spring& q) { return std::tie(p.a, p.b) < std::tie(q.a, q.b); });
    std::vector<Spring> out;
    for (const Spring& p : pieces) {
      if (out.empty() || out.back().a != p.a || out.back().b != p.b)
        out.push_back({p.a, p.b, (x[p.a] - x[p.b]).norm(), 0.0});
      out.back().stiffness += p.stiffness;
    }
    for (Spring& s : out) {
      if (!(s.rest_length > 0.0))
        throw InputError(fmt::format("mass-spring: nodes {} and {} coincide: a spring needs a rest length", s.a, s.b));
      s.stiffness /= s.rest_length * s.rest_length;
    }
    return out;
  }

  static double stiffest(const std::vector<Spring>& springs) {
    double k = 0.0;
    for (const Spring& s : springs) k = std::max(k, s.stiffness);
    return k;
  }

  template <class Visit>
  static void for_each_entry(const Spring& s, Visit&& visit) {
    const std::int32_t ends[2] = {s.a, s.b};
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            visit(9 * (2 * i + j) + 3 * r + c, Eigen::Index(3 * ends[i] + r), Eigen::Index(3 * ends[j] + c));
  }

  double evaluate(const Eigen::VectorXd& u, const Eigen::VectorXd& f, Eigen::VectorXd* gradient) {
    const auto rest = mesh.rest_nodes();
    if (gradient) *gradient = -f, last_u = u;
    double energy = -f.dot(u);
    for (const Spring& s : springs) {
      const Vec3 d = (rest[s.b] + u.segment<3>(3 * s.b)) - (rest[s.a] + u.segment<3>(3 * s.a));
      const double length = d.norm();
      const double stretch = length - s.rest_length;
      energy += 0.5 * s.stiffness * stretch * stretch;
      if (!gradient) continue;
      const Vec3 force = length > 0.0 ? Vec3(s.stiffness * stretch / length * d) : Vec3::Zero();
      gradient->segment<3>(3 * s.b) += force;
      gradient->segment<3>(3 * s.a) -= force;
    }
    return energy;
  }

  // k [n n^T + (1 - L0/l)(I - n n^T)]; a compressed spring's negative transverse term is dropped
  // when `positive` is asked for.
  const SparseMatrix& tangent(bool positive) {
    const auto rest = mesh.rest_nodes();
    std::fill(hessian.valuePtr(), hessian.valuePtr() + hessian.nonZeros(), 0.0);
    double* values = hessian.valuePtr();
    for (std::size_t k = 0; k < springs.size(); ++k) {
      const Spring& s = springs[k];
      const Vec3 d = (rest[s.b] + last_u.segment<3>(3 * s.b)) - (rest[s.a] + last_u.segment<3>(3 * s.a));
      const double length = d.norm();
      const Vec3 dir = length > 0.0 ? Vec3(d / length) : Vec3::UnitX();
      double transverse = length > 0.0 ? 1.0 - s.rest_length / length : 0.0;
      if (positive) transverse = std::max(0.0, transverse);
      const Eigen::Matrix3d nn = dir * dir.transpose();
      const Eigen::Matrix3d block = s.stiffness * (nn + transverse * (Eigen::Matrix3d::Identity() - nn));
      for (int pair = 0; pair < 4; ++pair) {
        const double sign = (pair == 0 || pair == 3) ? 1.0 : -1.0;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            if (const std::int32_t slot = slots[k][9 * pair + 3 * r + c]; slot >= 0) values[slot] += sign * block(r, c);
      }
    }
    return hessian;
  }
};

MassSpring::MassSpring(const Mesh& mesh, MaterialMap materials, NewtonOptions options)
    : DeformationSource(mesh), m(std::make_unique<Impl>(mesh, materials, options)) {}
MassSpring::~MassSpring() = default;

void MassSpring::set_boundary_conditions(const BoundaryConditions& bc) {
  m->loads.set(bc, m_mesh.num_nodes(), "mass-spring");
}

SolveReport MassSpring::solve() { return solve_quasi_static(m->solver, *m, m->loads, m_u); }

}  // namespace warpslice
