#pragma once

#include <pybind11/pybind11.h>

#include "peduncle/core/base/Error.h"

namespace peduncle::python {

/// Registers peduncle.Error (an Exception with `file`, `reason` and `kind` attributes; str() is
/// "FILE: REASON") and the translation of core errors into it.
void bindErrors(pybind11::module_& m);

/// Throws `error` as peduncle.Error (a C++ exception that the registered translator turns into
/// the Python one).
[[noreturn]] void raise(const core::Error& error);

/// The value of `result`, or peduncle.Error.
template <typename T>
T take(core::Result<T>&& result) {
  if (!result.ok())
    raise(result.error());
  return std::move(result).value();
}
inline void check(const core::Status& status) {
  if (!status.ok())
    raise(status.error());
}

}  // namespace peduncle::python
