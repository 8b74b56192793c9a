// The Python module `grindforce`: the laws, the simulator, calibration and the stability verdict,
// bound from the same C++ the command line runs (python/README in the repository's README).

#include <pybind11/pybind11.h>

#include <exception>
#include <new>
#include <stdexcept>

#include "bindings.hpp"

namespace grindforce::python {

SignalCheck::SignalCheck() : last_(std::chrono::steady_clock::now()) {
  // signal handlers run on the main thread only: elsewhere interrupted() never takes the GIL
  const py::object ident = py::module_::import("threading").attr("main_thread")().attr("ident");
  main_thread_ = py::cast<unsigned long>(ident) == PyThread_get_thread_ident();
}

bool SignalCheck::interrupted() {
  // a handler raised before, or it is not yet time to look again
  if (error_) return true;
  if (!main_thread_) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < kInterval) return false;
  last_ = now;
  // the handlers, with the GIL for a moment; their exception kept for raise_if_interrupted()
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) error_ = std::make_unique<py::error_already_set>();
  return error_ != nullptr;
}

sim::CancelHook SignalCheck::hook() noexcept {
  return {[](void* self) { return static_cast<SignalCheck*>(self)->interrupted(); }, this};
}

void SignalCheck::raise_if_interrupted() {
  if (!error_) return;
  py::error_already_set error = std::move(*error_);
  error_.reset();
  throw error;
}

std::optional<std::size_t> utf8_error(std::string_view text) noexcept {
  // each sequence: its lead byte's length, then continuation bytes in the range that excludes
  // overlong forms, surrogates (U+D800..U+DFFF) and code points above U+10FFFF, as Python decodes
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = b[i];
    std::size_t length = 1;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c < 0x80) {
      ++i;
      continue;
    }
    if (c >= 0xC2 && c <= 0xDF) length = 2;
    else if (c >= 0xE0 && c <= 0xEF)
      length = 3, lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    else if (c >= 0xF0 && c <= 0xF4)
      length = 4, lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    else
      return i;
    if (i + length > n) return i;
    if (b[i + 1] < lo || b[i + 1] > hi) return i;
    for (std::size_t j = 2; j < length; ++j)
      if (b[i + j] < 0x80 || b[i + j] > 0xBF) return i;
    i += length;
  }
  return std::nullopt;
}

namespace {

// the Python exception pybind11 raises for `e` (its own translation, detail/internals.h)
PyObject* python_type(const std::exception& e) {
  if (dynamic_cast<const py::type_error*>(&e)) return PyExc_TypeError;
  if (dynamic_cast<const py::index_error*>(&e) || dynamic_cast<const std::out_of_range*>(&e)) return PyExc_IndexError;
  if (dynamic_cast<const py::key_error*>(&e)) return PyExc_KeyError;
  if (dynamic_cast<const std::bad_alloc*>(&e)) return PyExc_MemoryError;
  if (dynamic_cast<const std::overflow_error*>(&e)) return PyExc_OverflowError;
  if (dynamic_cast<const py::value_error*>(&e) || dynamic_cast<const std::invalid_argument*>(&e) ||
      dynamic_cast<const std::domain_error*>(&e) || dynamic_cast<const std::length_error*>(&e) ||
      dynamic_cast<const std::range_error*>(&e))
    return PyExc_ValueError;
  return PyExc_RuntimeError;
}

// a C++ message that is not UTF-8 (a file's bytes quoted in it) keeps its text: Python's
// PyErr_SetString, which pybind11 raises with, cannot decode it and raises the type with no
// message at all (ValueError('')); here its bad bytes are shown as \xNN instead
void translate_non_utf8(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::exception& e) {
    const std::string_view what = e.what();
    if (!utf8_error(what)) throw;
    const py::object message = py::reinterpret_steal<py::object>(
        PyUnicode_DecodeUTF8(what.data(), static_cast<py::ssize_t>(what.size()), "backslashreplace"));
    if (!message) throw py::error_already_set();
    PyErr_SetObject(python_type(e), message.ptr());
  }
}

}  // namespace

py::array_t<double> view(const double* data, std::size_t n, py::handle owner, std::size_t stride) {
  // a view on the owner's memory, marked read-only so the C++ results stay as computed
  py::array_t<double> a({static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(stride)}, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array_t<double> view2d(const double* data, std::size_t rows, std::size_t cols, std::size_t row_stride,
                           py::handle owner) {
  // rows of `cols` consecutive doubles, `row_stride` bytes apart
  py::array_t<double> a({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)},
                        {static_cast<py::ssize_t>(row_stride), static_cast<py::ssize_t>(sizeof(double))}, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array_t<double> copy(const std::vector<double>& values) {
  // an array that owns its copy
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

}  // namespace grindforce::python

PYBIND11_MODULE(grindforce, m) {
  namespace gp = grindforce::python;
  m.doc() =
      "grindforce: constant-force control for grinding robots (the Wu, Guo & Sun DPAVIC controller).\n\n"
      "The same C++ as the `grindforce` command line: the impedance laws (ImpedanceParams,\n"
      "ImpedanceController, TrackingDifferentiator), scenarios and the simulator (load_scenario,\n"
      "simulate, compare), the exact stability verdict (stability, analyze_stability,\n"
      "stiffness_margin) and the gravity calibration (calibrate, suggest_poses, GravityCompensator).\n"
      "Every series is a NumPy float64 array in SI units; a bad value raises ValueError with the C++\n"
      "message; the per-sample calls return a Status, as in C++. Simulations release the GIL; one\n"
      "object used from many threads serialises its runs, and Ctrl-C stops a long call (KeyboardInterrupt).";
  m.attr("__version__") = GRINDFORCE_VERSION;
  pybind11::register_local_exception_translator(&gp::translate_non_utf8);
#ifdef GRINDFORCE_WITH_MUJOCO
  m.attr("has_mujoco") = true;
#else
  m.attr("has_mujoco") = false;
#endif
  gp::bind_laws(m);
  gp::bind_simulation(m);
  gp::bind_gravity(m);
}
