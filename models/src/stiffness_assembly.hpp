#pragma once
// Private: assembly of element-block matrices into one sparse pattern, fixed for the mesh's life,
// so that re-assembly (corotational iterations) is a scatter-add and the factorization's symbolic
// analysis is done once (constraints are applied by TangentFactorization, in the same pattern).
#include <vector>

#include <Eigen/Sparse>

#include "warpslice/core/mesh.hpp"

namespace warpslice::models_detail {

using SparseMatrix = Eigen::SparseMatrix<double>;

/// Over every node of every element (3 DOFs per node, node-major), whatever the element type.
class StiffnessAssembly {
 public:
  explicit StiffnessAssembly(const Mesh& mesh);

  /// Sets the lower triangle of the matrix to the sum of element(e) over elements; element(e)
  /// returns the (3 n) x (3 n) matrix of element e's n nodes.
  template <class ElementBlock>
  void assemble(ElementBlock&& element) {
    std::fill(m_matrix.valuePtr(), m_matrix.valuePtr() + m_matrix.nonZeros(), 0.0);
    double* values = m_matrix.valuePtr();
    const int d = m_element_dofs;
    for (std::size_t e = 0; e < m_num_elements; ++e) {
      const auto k = element(e);
      const std::int32_t* slot = &m_slots[static_cast<std::size_t>(d * d) * e];
      for (int c = 0; c < d; ++c)
        for (int r = 0; r < d; ++r)
          if (slot[d * c + r] >= 0) values[slot[d * c + r]] += k(r, c);
    }
  }

  const SparseMatrix& matrix() const { return m_matrix; }
  /// K u with the full symmetric matrix.
  Eigen::VectorXd multiply(const Eigen::VectorXd& u) const;

 private:
  std::size_t m_num_elements;
  int m_element_dofs;
  SparseMatrix m_matrix;              // lower triangle
  std::vector<std::int32_t> m_slots;  // per element, dofs x dofs (column-major): value index or -1 (upper)
};

}  // namespace warpslice::models_detail
