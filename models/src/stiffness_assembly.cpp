#include "stiffness_assembly.hpp"

#include <algorithm>

namespace warpslice::models_detail {

StiffnessAssembly::StiffnessAssembly(const Mesh& mesh) : m_num_elements(mesh.num_elements()) {
  const auto n = static_cast<Eigen::Index>(3 * mesh.num_nodes());
  auto dof = [&](std::span<const std::int32_t> t, int local) { return 3 * t[local / 3] + local % 3; };
  std::vector<Eigen::Triplet<double>> pattern;
  m_slot_begin.reserve(mesh.num_elements() + 1);
  m_slot_begin.push_back(0);
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    const auto d = static_cast<std::size_t>(3 * mesh.nodes_per_element(e));
    m_slot_begin.push_back(m_slot_begin.back() + d * d);
  }
  pattern.reserve(m_slot_begin.back() / 2 + mesh.num_elements() + static_cast<std::size_t>(n));
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    const auto t = mesh.element_nodes(e);
    const int d = 3 * static_cast<int>(t.size());
    for (int c = 0; c < d; ++c)
      for (int r = 0; r < d; ++r)
        if (dof(t, r) >= dof(t, c)) pattern.emplace_back(dof(t, r), dof(t, c), 0.0);
  }
  for (Eigen::Index k = 0; k < n; ++k) pattern.emplace_back(k, k, 0.0);  // every diagonal present
  m_matrix.resize(n, n);
  m_matrix.setFromTriplets(pattern.begin(), pattern.end());
  m_matrix.makeCompressed();
  m_slots.assign(m_slot_begin.back(), -1);
  const int* outer = m_matrix.outerIndexPtr();
  const int* inner = m_matrix.innerIndexPtr();
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    const auto t = mesh.element_nodes(e);
    const int d = 3 * static_cast<int>(t.size());
    for (int c = 0; c < d; ++c)
      for (int r = 0; r < d; ++r) {
        const int row = dof(t, r), col = dof(t, c);
        if (row < col) continue;
        const int* at = std::lower_bound(inner + outer[col], inner + outer[col + 1], row);
        m_slots[m_slot_begin[e] + static_cast<std::size_t>(d * c + r)] = static_cast<std::int32_t>(at - inner);
      }
  }
}

Eigen::VectorXd StiffnessAssembly::multiply(const Eigen::VectorXd& u) const {
  return m_matrix.selfadjointView<Eigen::Lower>() * u;
}

}  // namespace warpslice::models_detail
