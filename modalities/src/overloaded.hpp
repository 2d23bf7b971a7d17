#pragma once
// std::visit over a variant with one lambda per alternative.

namespace warpslice {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
// Written out: clang 14 (the fuzz build) does not deduce aggregate templates by itself.
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace warpslice
