// shellik.ErrorCode and shellik.Error: a Status crosses into Python as an
// exception that carries its code and its message.
#include <Python.h>

#include "common.h"

namespace shellik::python {

namespace {
PyObject* g_error_type = nullptr;  // shellik.Error, owned by the module
}

void raise(ErrorCode code, const std::string& message) { throw StatusError{code, message}; }

void check(const Status& status) {
  if (!status.ok()) throw StatusError{status.code(), status.message()};
}

void register_errors(py::module_& m) {
  py::enum_<ErrorCode>(m, "ErrorCode", "The runtime's error codes (shellik/status.h); values never renumbered.")
      .value("OK", ErrorCode::kOk)
      .value("INVALID_ARGUMENT", ErrorCode::kInvalidArgument)
      .value("INDEX_OUT_OF_RANGE", ErrorCode::kIndexOutOfRange)
      .value("DEGENERATE_TRIANGLE", ErrorCode::kDegenerateTriangle)
      .value("NON_MANIFOLD_EDGE", ErrorCode::kNonManifoldEdge)
      .value("INCONSISTENT_ORIENTATION", ErrorCode::kInconsistentOrientation)
      .value("ISOLATED_VERTEX", ErrorCode::kIsolatedVertex)
      .value("CONNECTIVITY_MISMATCH", ErrorCode::kConnectivityMismatch)
      .value("NON_FINITE_INPUT", ErrorCode::kNonFiniteInput)
      .value("EMPTY_MESH", ErrorCode::kEmptyMesh)
      .value("NON_MANIFOLD_VERTEX", ErrorCode::kNonManifoldVertex)
      .value("NUMERICAL_FAILURE", ErrorCode::kNumericalFailure)
      .value("CORRUPT_ASSET", ErrorCode::kCorruptAsset)
      .value("UNSUPPORTED_VERSION", ErrorCode::kUnsupportedVersion)
      .value("GPU_FAILURE", ErrorCode::kGpuFailure)
      .value("OUT_OF_MEMORY", ErrorCode::kOutOfMemory)
      .value("OUT_OF_REACH", ErrorCode::kOutOfReach);

  // A ValueError, so that code catching bad values catches it too.
  g_error_type = PyErr_NewExceptionWithDoc(
      "shellik.Error",
      "A refusal or failure of the library: .code (shellik.ErrorCode) and .message (what, where, why). "
      "Whatever raised it changed nothing.",
      PyExc_ValueError, nullptr);
  if (!g_error_type) throw py::error_already_set();
  m.add_object("Error", py::handle(g_error_type));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& e) {
      py::gil_scoped_acquire gil;
      const std::string text = e.message + " (" + to_string(e.code) + ")";
      py::object error = py::reinterpret_steal<py::object>(
          PyObject_CallFunction(g_error_type, "s", text.c_str()));
      if (!error) return;  // the call's own exception stands
      error.attr("code") = py::cast(e.code);
      error.attr("message") = py::str(e.message);
      PyErr_SetObject(g_error_type, error.ptr());
    }
  });
}

}  // namespace shellik::python
