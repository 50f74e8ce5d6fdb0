// Shared pieces of the Python module: the error type, the array checks and
// the objects that hold the runtime's state alive for Python.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "shellik/asset.h"
#include "shellik/instance.h"
#include "shellik/status.h"

namespace shellik::python {

namespace py = pybind11;

// Thrown by the bindings, translated into shellik.Error (a ValueError) that
// carries the code (shellik.ErrorCode) and the message.
struct StatusError {
  ErrorCode code;
  std::string message;
};
[[noreturn]] void raise(ErrorCode code, const std::string& message);
// Raises when `status` is not ok: shellik.Error with its code and message.
void check(const Status& status);
void register_errors(py::module_& m);

// --- arrays ---------------------------------------------------------------

// A buffer the runtime writes into: float32, (n, 3) C-contiguous or flat
// (3n,), writable. Any object with the buffer protocol (a NumPy array, an
// array.array('f'), a memoryview). The view is held (the exporter cannot
// resize it) as long as this object lives.
struct Float3Buffer {
  py::object owner;
  std::unique_ptr<Py_buffer, void (*)(Py_buffer*)> view{nullptr, nullptr};
  std::span<Float3> span;
};
// `what` names the argument in the message; `count` the rows it must have.
Float3Buffer float3_output(const py::handle& object, std::size_t count, const char* what);

// Inputs are converted: float arrays of any float dtype (float64 is copied to
// float64 as given), integer arrays of any integer dtype. Other dtypes (a
// string, an object array, a float where indices are meant) and wrong shapes
// are refused with kInvalidArgument; NaN or Inf with kNonFiniteInput.
std::vector<Vec3> vec3_input(const py::handle& object, const char* what, std::ptrdiff_t rows = -1);
std::vector<double> double_input(const py::handle& object, const char* what, std::ptrdiff_t count = -1);
std::vector<float> float_input(const py::handle& object, const char* what, std::ptrdiff_t count = -1);
std::vector<std::int32_t> index_input(const py::handle& object, const char* what, std::ptrdiff_t columns,
                                      std::ptrdiff_t rows = -1);
// A 3x4 or 4x4 matrix (the last row of a 4x4 must be 0 0 0 1).
Eigen::Matrix<double, 3, 4> matrix34_input(const py::handle& object, const char* what);

// A read-only NumPy view of memory that `base` keeps alive.
py::array readonly_view(py::dtype dtype, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                        const void* data, py::handle base);
py::array writable_view(py::dtype dtype, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                        void* data, py::handle base);

// --- held state -------------------------------------------------------------

// An Asset and the bytes it reads in place (Asset::open: the blob outlives
// the Asset, 16-byte aligned). Shared by the Python Asset object and every
// Instance made from it, so the asset outlives its instances whatever Python
// frees first.
struct AssetHolder {
  std::vector<std::byte> bytes;
  Asset asset;
};
using AssetPtr = std::shared_ptr<AssetHolder>;
// Validates the bytes into a new holder; raises shellik.Error if refused.
AssetPtr open_asset(std::vector<std::byte> bytes);

// One Instance and the asset it plays. `busy` refuses a second thread while
// one solves with the GIL released (an Instance is one thread's at a time).
struct InstanceHolder {
  AssetPtr asset;
  std::unique_ptr<Instance> instance;
  std::vector<std::int32_t> soft_handles;
  std::atomic<bool> busy{false};
};
using InstancePtr = std::shared_ptr<InstanceHolder>;

// Marks an instance in use for a scope; raises if another thread has it.
class InstanceUse {
 public:
  explicit InstanceUse(InstanceHolder& holder);
  ~InstanceUse();
  InstanceUse(const InstanceUse&) = delete;
  InstanceUse& operator=(const InstanceUse&) = delete;

 private:
  InstanceHolder& holder_;
};

// A fixed list of handle targets whose points, transforms and weights are
// NumPy views into the HandleTargets themselves (no copy per frame).
struct Targets {
  std::vector<HandleTarget> targets;  // never resized after construction
};
using TargetsPtr = std::shared_ptr<Targets>;

// The handle index of a name (str) or an index (int) on `asset`; raises kInvalidArgument.
std::int32_t handle_index(const Asset& asset, const py::handle& key);

void register_runtime(py::module_& m);
void register_jobs(py::module_& m);
void register_bake(py::module_& m);

}  // namespace shellik::python
