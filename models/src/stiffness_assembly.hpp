#pragma once
// Private: assembly of element-block matrices into one sparse pattern, fixed for the mesh's life,
// so that re-assembly (corotational iterations) is a scatter-add and the factorization's symbolic
// analysis is done once (constraints are applied by TangentFactorization, in the same pattern).
#include <vector>

#include <Eigen/Sparse>

#include "warpslice/core/mesh.hpp"

namespace warpslice::models_detail {

using SparseMatrix = Eigen::SparseMatrix<double>;

/// Over every node of every element (3 DOFs per node, node-major), whatever the element types.
class StiffnessAssembly {
 public:
  explicit StiffnessAssembly(const Mesh& mesh);

  /// Sets the lower triangle of the matrix to the sum of element(e) over elements; element(e)
  /// returns the (3 n) x (3 n) matrix of element e's n nodes.
  template <class ElementBlock>
  void assemble(ElementBlock&& element) {
    clear();
    for (std::size_t e = 0; e < m_num_elements; ++e) add(e, element(e));
  }
  /// Zeroes the matrix, for add() to sum into.
  void clear() { std::fill(m_matrix.valuePtr(), m_matrix.valuePtr() + m_matrix.nonZeros(), 0.0); }
  /// Adds element e's (3 n) x (3 n) matrix (n its nodes, in their order).
  template <class Block>
  void add(std::size_t e, const Block& k) {
    double* values = m_matrix.valuePtr();
    const auto d = static_cast<int>(k.rows());
    const std::int32_t* slot = &m_slots[m_slot_begin[e]];
    for (int c = 0; c < d; ++c)
      for (int r = 0; r < d; ++r)
        if (slot[d * c + r] >= 0) values[slot[d * c + r]] += k(r, c);
  }

  const SparseMatrix& matrix() const { return m_matrix; }
  /// K u with the full symmetric matrix.
  Eigen::VectorXd multiply(const Eigen::VectorXd& u) const;

 private:
  std::size_t m_num_elements;
  SparseMatrix m_matrix;                  // lower triangle
  std::vector<std::int32_t> m_slots;      // per element, dofs x dofs (column-major): value index or -1 (upper)
  std::vector<std::size_t> m_slot_begin;  // element e's slots start at m_slots[m_slot_begin[e]]
};

}  // namespace warpslice::models_detail
