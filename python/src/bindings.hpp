#pragma once
//! \file bindings.hpp
//! \brief The parts of the Python module `grindforce`, one function per part, and the helpers they share.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grindforce/core/stability.hpp"
#include "grindforce/sim/simulation.hpp"

namespace grindforce::python {

namespace py = pybind11;

//! The laws, the tracking differentiator, the step metrics and the exact stability analysis (core).
void bind_laws(py::module_& m);
//! Scenarios, the simulator, comparisons and a scenario's stability report (sim).
void bind_simulation(py::module_& m);
//! Gravity compensation and the identification of the tool (core, calibrate).
void bind_gravity(py::module_& m);

//! A 1-D float64 array viewing `n` doubles at `data` (stride `stride` bytes), kept alive by
//! `owner`, read-only: zero copy.
py::array_t<double> view(const double* data, std::size_t n, py::handle owner, std::size_t stride = sizeof(double));

//! A 2-D float64 array of `rows` x `cols` viewing `data` (row stride `row_stride` bytes), kept
//! alive by `owner`, read-only: zero copy.
py::array_t<double> view2d(const double* data, std::size_t rows, std::size_t cols, std::size_t row_stride,
                           py::handle owner);

//! A stiffness interval as the tuple (lo, hi) [N/m], or None.
std::optional<std::pair<double, double>> stiffness_interval(const std::optional<StiffnessInterval>& interval);

//! A new 1-D float64 array holding a copy of `values`.
py::array_t<double> copy(const std::vector<double>& values);

//! Ctrl-C for code that runs without the GIL: at most every kInterval of work it takes the GIL for
//! a moment and runs Python's signal handlers (PyErr_CheckSignals), so a KeyboardInterrupt arrives
//! within about 0.1 s. Made with the GIL held; only the main thread runs handlers, so on any other
//! thread it never takes the GIL. One object per call: it is not shared between threads.
class SignalCheck {
 public:
  //! Longest work between two checks [s].
  static constexpr std::chrono::milliseconds kInterval{20};
  //! Samples of a binding's own loop between two looks at the clock (about 0.1 ms of step()).
  static constexpr std::size_t kPollSamples = 4096;

  //! Notes whether the calling thread is Python's main thread (call with the GIL).
  SignalCheck();
  //! True when a signal handler raised (the loop must stop); call without the GIL.
  bool interrupted();
  //! The hook a Simulation's run asks (sim::CancelScope), calling interrupted().
  sim::CancelHook hook() noexcept;
  //! With the GIL: raises the handler's exception (e.g. KeyboardInterrupt), if one raised.
  void raise_if_interrupted();

 private:
  bool main_thread_{false};
  std::chrono::steady_clock::time_point last_{};
  std::unique_ptr<py::error_already_set> error_;
};

//! `text` is valid UTF-8: the byte offset of the first byte that is not, or std::nullopt.
std::optional<std::size_t> utf8_error(std::string_view text) noexcept;

//! A `T` from keyword arguments: each sets the bound attribute of that name on a default `T`
//! (so the attribute's own conversion applies); an unknown name raises TypeError listing the known.
template <typename T>
T from_kwargs(const py::kwargs& kwargs, const char* type) {
  py::object object = py::cast(T{});
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::cast<std::string>(key);
    // only the data fields: a name starting with '_' or a method is no field
    const bool field = name.empty() || name[0] != '_' ? py::hasattr(object, name.c_str()) : false;
    if (!field || PyCallable_Check(object.attr(name.c_str()).ptr()))
      throw py::type_error(std::string(type) + ": unknown field '" + name + "'; see help(grindforce." + type + ")");
    py::setattr(object, key, value);
  }
  return object.cast<T>();
}

//! The constructor `T(**fields)`: from_kwargs(), then T's own validate() (ValueError with its message).
template <typename T>
auto kwargs_init(const char* type) {
  return py::init([type](const py::kwargs& kwargs) {
    const auto value = from_kwargs<T>(kwargs, type);
    value.validate();
    return value;
  });
}

}  // namespace grindforce::python
