// Array checks and views: what crosses between NumPy (or any buffer) and the
// runtime's spans. Every check happens before the runtime is called, so a
// refused array changes nothing.
#include <cmath>
#include <cstring>

#include "common.h"

namespace shellik::python {

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string describe(const py::array& a) {
  return shape_text(a) + " " + py::str(a.dtype()).cast<std::string>();
}

// The object as a NumPy array of numbers (a list converts), else kInvalidArgument.
py::array as_array(const py::handle& object, const char* what) {
  if (object.is_none()) raise(ErrorCode::kInvalidArgument, std::string(what) + ": None is not an array");
  py::array a;
  try {
    a = py::array::ensure(object);
  } catch (const py::error_already_set&) {
  }
  if (!a) raise(ErrorCode::kInvalidArgument, std::string(what) + ": not an array of numbers");
  return a;
}

char kind_of(const py::array& a) { return a.dtype().kind(); }

// Float inputs take floats and integers (exactly representable), never bool,
// complex, strings or objects.
py::array_t<double, py::array::c_style | py::array::forcecast> float_array(const py::handle& object, const char* what) {
  const py::array a = as_array(object, what);
  const char k = kind_of(a);
  if (k != 'f' && k != 'i' && k != 'u')
    raise(ErrorCode::kInvalidArgument, std::string(what) + ": expected floats, got dtype " +
                                           py::str(a.dtype()).cast<std::string>());
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

void check_finite(const double* v, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      raise(ErrorCode::kNonFiniteInput, std::string(what) + ": element " + std::to_string(i) + " is " +
                                            (std::isnan(v[i]) ? "NaN" : "infinite"));
}

}  // namespace

Float3Buffer float3_output(const py::handle& object, std::size_t count, const char* what) {
  const std::string name(what);
  if (!PyObject_CheckBuffer(object.ptr()))
    raise(ErrorCode::kInvalidArgument, name + ": expected a writable float32 buffer (a NumPy array of shape (" +
                                           std::to_string(count) + ", 3)), got " +
                                           py::str(py::type::handle_of(object)).cast<std::string>());
  Float3Buffer out;
  out.owner = py::reinterpret_borrow<py::object>(object);
  out.view = std::unique_ptr<Py_buffer, void (*)(Py_buffer*)>(new Py_buffer{}, [](Py_buffer* v) {
    PyBuffer_Release(v);
    delete v;
  });
  if (PyObject_GetBuffer(object.ptr(), out.view.get(), PyBUF_WRITABLE | PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) != 0) {
    PyErr_Clear();
    out.view.get_deleter() = [](Py_buffer* v) { delete v; };
    raise(ErrorCode::kInvalidArgument, name + ": expected a writable, C-contiguous float32 buffer of shape (" +
                                           std::to_string(count) + ", 3)");
  }
  const Py_buffer& v = *out.view;
  const std::string format = v.format ? v.format : "B";
  const bool is_float = format == "f" || format == "<f" || format == "=f" || format == "@f";
  std::string shape;
  for (int d = 0; d < v.ndim; ++d) shape += (d ? ", " : "") + std::to_string(v.shape[d]);
  const bool rows = v.ndim == 2 && v.shape[0] == static_cast<py::ssize_t>(count) && v.shape[1] == 3;
  const bool flat = v.ndim == 1 && v.shape[0] == static_cast<py::ssize_t>(3 * count);
  if (!is_float || v.itemsize != 4 || !(rows || flat))
    raise(ErrorCode::kInvalidArgument, name + ": expected float32 of shape (" + std::to_string(count) + ", 3) or (" +
                                           std::to_string(3 * count) + ",), got format '" + format + "' shape (" +
                                           shape + ")");
  out.span = std::span<Float3>(static_cast<Float3*>(v.buf), count);
  return out;
}

std::vector<Vec3> vec3_input(const py::handle& object, const char* what, std::ptrdiff_t rows) {
  const auto a = float_array(object, what);
  if (a.ndim() != 2 || a.shape(1) != 3 || (rows >= 0 && a.shape(0) != rows))
    raise(ErrorCode::kInvalidArgument, std::string(what) + ": expected shape (" +
                                           (rows >= 0 ? std::to_string(rows) : std::string("n")) + ", 3), got " +
                                           describe(a));
  const std::size_t n = static_cast<std::size_t>(a.shape(0));
  check_finite(a.data(), 3 * n, what);
  std::vector<Vec3> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = Vec3(a.data()[3 * i], a.data()[3 * i + 1], a.data()[3 * i + 2]);
  return out;
}

std::vector<double> double_input(const py::handle& object, const char* what, std::ptrdiff_t count) {
  const auto a = float_array(object, what);
  if (a.ndim() != 1 || (count >= 0 && a.shape(0) != count))
    raise(ErrorCode::kInvalidArgument, std::string(what) + ": expected shape (" +
                                           (count >= 0 ? std::to_string(count) : std::string("n")) + ",), got " +
                                           describe(a));
  check_finite(a.data(), static_cast<std::size_t>(a.shape(0)), what);
  return std::vector<double>(a.data(), a.data() + a.shape(0));
}

std::vector<float> float_input(const py::handle& object, const char* what, std::ptrdiff_t count) {
  const std::vector<double> d = double_input(object, what, count);
  std::vector<float> out(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) out[i] = static_cast<float>(d[i]);
  return out;
}

std::vector<std::int32_t> index_input(const py::handle& object, const char* what, std::ptrdiff_t columns,
                                      std::ptrdiff_t rows) {
  const py::array a = as_array(object, what);
  const char k = kind_of(a);
  if (k != 'i' && k != 'u')
    raise(ErrorCode::kInvalidArgument, std::string(what) + ": expected integers, got dtype " +
                                           py::str(a.dtype()).cast<std::string>());
  const bool shape_ok = columns > 0 ? (a.ndim() == 2 && a.shape(1) == columns) : a.ndim() == 1;
  if (!shape_ok || (rows >= 0 && a.shape(0) != rows))
    raise(ErrorCode::kInvalidArgument,
          std::string(what) + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : std::string("n")) +
              (columns > 0 ? ", " + std::to_string(columns) + ")" : std::string(",)")) + ", got " + describe(a));
  const auto wide = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<std::int32_t> out(static_cast<std::size_t>(wide.size()));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::int64_t v = wide.data()[i];
    if (v < 0 || v > INT32_MAX)
      raise(ErrorCode::kIndexOutOfRange, std::string(what) + ": element " + std::to_string(i) + " is " +
                                             std::to_string(v) + ", not an index");
    out[i] = static_cast<std::int32_t>(v);
  }
  return out;
}

Eigen::Matrix<double, 3, 4> matrix34_input(const py::handle& object, const char* what) {
  const auto a = float_array(object, what);
  const bool m34 = a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 4;
  const bool m44 = a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4;
  if (!m34 && !m44) raise(ErrorCode::kInvalidArgument, std::string(what) + ": expected a 3x4 or 4x4 matrix, got " + describe(a));
  check_finite(a.data(), static_cast<std::size_t>(a.size()), what);
  if (m44) {
    const double* last = a.data() + 12;
    if (last[0] != 0 || last[1] != 0 || last[2] != 0 || last[3] != 1)
      raise(ErrorCode::kInvalidArgument, std::string(what) + ": the last row of a 4x4 matrix must be 0 0 0 1");
  }
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = a.data()[4 * r + c];
  return m;
}

namespace {
py::array make_view(py::dtype dtype, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides, const void* data,
                    py::handle base, bool writable) {
  py::array a(std::move(dtype), std::move(shape), std::move(strides), data, base);
  if (!writable) py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
}  // namespace

py::array readonly_view(py::dtype dtype, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                        const void* data, py::handle base) {
  return make_view(std::move(dtype), std::move(shape), std::move(strides), data, base, false);
}

py::array writable_view(py::dtype dtype, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides, void* data,
                        py::handle base) {
  return make_view(std::move(dtype), std::move(shape), std::move(strides), data, base, true);
}

}  // namespace shellik::python
