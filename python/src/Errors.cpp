#include "Errors.h"

namespace py = pybind11;

namespace peduncle::python {

namespace {
// The Python class, created once at import (kept alive by the module that holds it).
PyObject* g_errorType = nullptr;
}  // namespace

void raise(const core::Error& error) {
  throw core::ErrorException(error);
}

void bindErrors(py::module_& m) {
  // A plain Exception subclass with the core error's parts as attributes, so callers branch on
  // `kind` ("io", "format", "invalid", "unsupported", "cancelled", "internal"), never the text.
  g_errorType = PyErr_NewExceptionWithDoc(
      "peduncle.Error",
      "An error from Peduncle Studio's core: `file` (may be empty), `reason` (for a person) and "
      "`kind` (io, format, invalid, unsupported, cancelled or internal). str() is 'FILE: REASON'.",
      PyExc_RuntimeError, nullptr);
  m.add_object("Error", py::handle(g_errorType));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const core::ErrorException& e) {
      const core::Error& err = e.error();
      py::object type = py::reinterpret_borrow<py::object>(g_errorType);
      py::object value = type(err.message());
      value.attr("file") = err.file;
      value.attr("reason") = err.reason;
      value.attr("kind") = core::errorKindName(err.kind);
      PyErr_SetObject(g_errorType, value.ptr());
    }
  });
}

}  // namespace peduncle::python
