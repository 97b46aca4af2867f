#pragma once

#include <pybind11/numpy.h>

#include <memory>
#include <vector>

namespace peduncle::python {

/// A numpy array that owns `values` (moved, not copied) and views it, shaped (n,) or (n, cols).
template <typename T>
pybind11::array_t<T> adopt(std::vector<T>&& values, pybind11::ssize_t cols = 0) {
  auto* owned = new std::vector<T>(std::move(values));
  pybind11::capsule base(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  const auto n = pybind11::ssize_t(owned->size());
  if (cols == 0)
    return pybind11::array_t<T>({n}, {pybind11::ssize_t(sizeof(T))}, owned->data(), base);
  return pybind11::array_t<T>({n / cols, cols},
                              {pybind11::ssize_t(sizeof(T)) * cols, pybind11::ssize_t(sizeof(T))},
                              owned->data(), base);
}

/// A numpy array that owns a row-major Eigen matrix (moved) and views it.
template <typename Matrix>
pybind11::array_t<typename Matrix::Scalar> adoptMatrix(Matrix&& m) {
  using T = typename Matrix::Scalar;
  static_assert(Matrix::IsRowMajor, "row-major only");
  auto* owned = new Matrix(std::move(m));
  pybind11::capsule base(owned, [](void* p) { delete static_cast<Matrix*>(p); });
  return pybind11::array_t<T>({pybind11::ssize_t(owned->rows()), pybind11::ssize_t(owned->cols())},
                              {pybind11::ssize_t(sizeof(T)) * pybind11::ssize_t(owned->cols()),
                               pybind11::ssize_t(sizeof(T))},
                              owned->data(), base);
}

}  // namespace peduncle::python
