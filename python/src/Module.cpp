// The peduncle Python module: Peduncle Studio's core (io, features, detector, evaluation, cut
// poses, synthetic data) over pybind11 and numpy. Long calls release the GIL and take an
// optional progress callback(fraction, message) that returns False to cancel.

#include <pybind11/pybind11.h>

#include "Errors.h"
#include "Pipeline.h"
#include "PyCloud.h"

namespace py = pybind11;

PYBIND11_MODULE(_peduncle, m) {
  m.doc() = "Peduncle Studio's core: clouds, features, the SVM detector, evaluation, cut poses";
  m.attr("__version__") = PEDUNCLE_VERSION;
  peduncle::python::bindErrors(m);
  peduncle::python::bindCloud(m);
  peduncle::python::bindPipeline(m);
  peduncle::python::bindModel(m);
  peduncle::python::bindData(m);
}
