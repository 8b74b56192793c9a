// The laws (ImpedanceParams, ImpedanceController), the tracking differentiator, the step metrics and
// the exact stability analysis, bound as in C++.

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <complex>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>

#include "bindings.hpp"
#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/metrics.hpp"
#include "grindforce/core/stability.hpp"
#include "grindforce/core/tracking_differentiator.hpp"
#include "grindforce/core/validation.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/position_loop.hpp"

namespace grindforce::python {
namespace {

// the desired and the measured force of run(), checked to be 1-D and equally long
using Series = py::array_t<double, py::array::c_style | py::array::forcecast>;

// the series run() can return, in the order of ImpedanceState's fields it copies
constexpr std::string_view kRunOutputs[] = {"dx", "dx_rate", "gamma", "f_reference", "error", "delta_b"};

void require_same_1d(const Series& a, const Series& b, const char* where) {
  // both one-dimensional, both as long
  if (a.ndim() != 1 || b.ndim() != 1 || a.shape(0) != b.shape(0))
    throw py::value_error(
        fmt::format("{}: f_desired and f_measured must be 1-D arrays of equal length (got {} and {} "
                    "dimensions, {} and {} samples)",
                    where, a.ndim(), b.ndim(), a.size(), b.size()));
}

void bind_enums(py::module_& m) {
  // the status of every per-sample call
  py::enum_<Status>(m, "Status", "Result of one control or compensation step; steps never raise, they return this.")
      .value("ok", Status::ok, "the step ran and its outputs are valid")
      .value("non_finite_input", Status::non_finite_input, "an input was NaN or infinite; the last command is held")
      .value("input_out_of_range", Status::input_out_of_range, "an input was outside its range; command held")
      .value("non_finite_state", Status::non_finite_state, "the update would be non-finite; command held")
      .value("output_out_of_range", Status::output_out_of_range, "the command would pass its limit; command held")
      .value("not_configured", Status::not_configured, "step called before a successful configure");
  // the laws, by the table of impedance_law.hpp
  py::enum_<ImpedanceLaw> law(m, "ImpedanceLaw", "Which impedance law a controller runs.");
  for (const LawTraits& t : kImpedanceLaws) law.value(std::string(t.name).c_str(), t.law, std::string(t.title).c_str());
  py::enum_<DampingAdaptation>(m, "DampingAdaptation", "How the adapted damping enters the impedance equation.")
      .value("product", DampingAdaptation::product, "b*Gamma(k), the project's default and the paper's analysis")
      .value("literal_lambda", DampingAdaptation::literal_lambda, "the paper's Eq. 17/19/20 literally, to compare");
  py::enum_<ContactPhase>(m, "ContactPhase", "Where the tool is in the contact transition.")
      .value("free_space", ContactPhase::free_space, "the measured force has not yet exceeded the threshold")
      .value("contact", ContactPhase::contact, "the first sample above it")
      .value("force_control", ContactPhase::force_control, "a later sample");
}

// a bool as Python writes it
const char* py_bool(bool b) { return b ? "True" : "False"; }

std::string params_repr(const ImpedanceParams& p) {
  // the law, then every numeric field as a scenario names it
  std::string s = fmt::format("ImpedanceParams(law={}, ts={}, use_ntd={}", to_string(p.law), p.ts, py_bool(p.use_ntd));
  for (const LawParameter& f : kImpedanceParameters)
    s += fmt::format(", {}={}", f.key == "lambda" ? "lambda_" : f.key, p.*f.field);
  return s + ")";
}

// a schema parameter's docstring: description [unit]; allowed values (who reads it)
std::string parameter_doc(const ranges::ParameterSpec& spec, std::string_view readers) {
  std::string doc = fmt::format("{} [{}]; {}", spec.description, spec.unit.empty() ? "-" : spec.unit,
                                validation::describe(spec));
  if (!readers.empty()) doc += fmt::format(" ({})", readers);
  return doc;
}

// the docstring of the plant table's field `key`, as a LoopPlant field
template <class S, std::size_t N>
std::string plant_doc(const std::array<ranges::Field<S>, N>& table, std::string_view key) {
  for (const auto& f : table)
    if (f.spec.key == key) return parameter_doc(f.spec, "");
  throw std::logic_error("no plant parameter " + std::string(key));
}

// the law parameter called `key`
const LawParameter& law_parameter(std::string_view key) {
  for (const LawParameter& f : kImpedanceParameters)
    if (f.key == key) return f;
  throw std::logic_error("no law parameter " + std::string(key));
}

// a law parameter's spec, as the docstrings read it
ranges::ParameterSpec spec_of(const LawParameter& f) { return {f.key, f.unit, f.allowed, f.description}; }

// "m [kg], b [N*s/m], k [N/m]": the keys with their units from the schema
std::string with_units(std::initializer_list<std::string_view> keys) {
  std::string out;
  for (const std::string_view key : keys) {
    const std::string_view unit = law_parameter(key).unit;
    out += fmt::format("{}{} [{}]", out.empty() ? "" : ", ", key, unit.empty() ? "-" : unit);
  }
  return out;
}

// the laws that read `group`, for a docstring: empty for every law
std::string law_readers(LawParameterGroup group) {
  if (group == LawParameterGroup::impedance || group == LawParameterGroup::common) return "";
  if (group == LawParameterGroup::ntd) return "when use_ntd";
  std::string out;
  for (const LawTraits& t : kImpedanceLaws)
    if (law_reads(t.law, group, true)) out += (out.empty() ? "" : ", ") + std::string(t.name);
  return out;
}

void bind_params(py::module_& m) {
  py::class_<ImpedanceParams> c(m, "ImpedanceParams",
                                "Parameters of an impedance controller (CIC, AVIC, DPAVIC or admittance by `law`).\n\n"
                                "ImpedanceParams(**fields): every field below by keyword, the rest at its default;\n"
                                "validated at once: a bad value raises ValueError naming the field, the value and\n"
                                "the allowed range (the C++ message). Fields a law does not read are not checked.");
  c.def(kwargs_init<ImpedanceParams>("ImpedanceParams"),
        "Sets the fields given by keyword (e.g. law=ImpedanceLaw.cic, m=1.0, b=10.0) and validates them.");
  // the fields that are no numbers
  c.def_readwrite("law", &ImpedanceParams::law, "which law runs (ImpedanceLaw)")
      .def_readwrite("use_ntd", &ImpedanceParams::use_ntd, "smooth the desired force through the NTD [bool]")
      .def_readwrite("adaptation", &ImpedanceParams::adaptation, "product (default) or literal_lambda")
      .def_readwrite("adapt_from_contact", &ImpedanceParams::adapt_from_contact,
                     "hold the adaptation at 0 until contact, then start it [bool]");
  // every number, its docstring from the schema (lambda is `lambda_`: a Python keyword)
  const auto number = [&c](const LawParameter& f, std::string_view readers) {
    const std::string name = f.key == "lambda" ? "lambda_" : std::string(f.key);
    c.def_readwrite(name.c_str(), f.field, parameter_doc(spec_of(f), readers).c_str());
  };
  for (const LawParameter& f : kImpedanceParameters) number(f, law_readers(f.group));
  number(kSampleTimeParameter, "");
  c.def(
       "validate", [](const ImpedanceParams& p) { p.validate(); },
       "Raises ValueError naming `ImpedanceParams.<field>`, the value and the range (after changing fields).")
      .def("__repr__", &params_repr)
      .def("__copy__", [](const ImpedanceParams& p) { return p; })
      .def_static("cic", &ImpedanceParams::cic, py::arg("m"), py::arg("b"), py::arg("k"),
                  fmt::format("CIC with {}; no NTD.", with_units({"m", "b", "k"})).c_str())
      .def_static("avic", &ImpedanceParams::avic, py::arg("m"), py::arg("b"), py::arg("k"), py::arg("sigma"),
                  fmt::format("AVIC with {} and update rate {}; no NTD.", with_units({"m", "b", "k"}),
                              with_units({"sigma"}))
                      .c_str())
      .def_static("dpavic", &ImpedanceParams::dpavic, py::arg("m"), py::arg("b"), py::arg("k"), py::arg("sigma"),
                  py::arg("kp"), py::arg("kd"), py::arg("ki"), py::arg("r"), py::arg("h"),
                  fmt::format("DPAVIC with {} and the NTD's {}.", with_units({"m", "b", "k", "sigma", "kp", "kd", "ki"}),
                              with_units({"r", "h"}))
                      .c_str())
      .def_static("admittance", &ImpedanceParams::admittance, py::arg("m"), py::arg("b"), py::arg("k"),
                  py::arg("compliance"), py::arg("r"), py::arg("h"),
                  fmt::format("Admittance with force feed-forward: {} on the force error, the feed-forward compliance "
                              "c_ff [{}] (feedforward_compliance) and the NTD's {}.",
                              with_units({"m", "b", "k"}), law_parameter("feedforward_compliance").unit,
                              with_units({"r", "h"}))
                      .c_str());
}

void bind_controller(py::module_& m) {
  // the state after the last step
  py::class_<ImpedanceState>(m, "ImpedanceState", "State of an impedance controller after its last valid sample.")
      .def_readonly("dx", &ImpedanceState::dx, "compensation displacement delta x(k), pressing-positive [m]")
      .def_readonly("feedforward", &ImpedanceState::feedforward, "its feed-forward part c_ff f_r (admittance) [m]")
      .def_readonly("dx_rate", &ImpedanceState::dx_rate, "its rate [m/s]")
      .def_readonly("dx_accel", &ImpedanceState::dx_accel, "its acceleration [m/s^2]")
      .def_readonly("gamma", &ImpedanceState::gamma, "adaptation state Gamma(k) [m/s]")
      .def_readonly("integral", &ImpedanceState::integral, "integral of the force error I(k) [N*s]")
      .def_readonly("error", &ImpedanceState::error, "force error eps(k) = f_r - f_m [N]")
      .def_readonly("error_rate", &ImpedanceState::error_rate, "its difference quotient [N/s]")
      .def_readonly("f_reference", &ImpedanceState::f_reference, "reference force f_r(k) [N]")
      .def_readonly("delta_b", &ImpedanceState::delta_b, "logged damping change Delta b [N*s/m]")
      .def_readonly("samples", &ImpedanceState::samples, "valid samples since reset")
      .def_readonly("phase", &ImpedanceState::phase, "the contact transition's phase (ContactPhase)")
      .def_readonly("contact_sample", &ImpedanceState::contact_sample, "k_c, the sample contact was detected at")
      .def_readonly("last_status", &ImpedanceState::last_status, "status of the last step (Status)");

  py::class_<ImpedanceController>(m, "ImpedanceController",
                                  "An impedance force controller: configured once, then one step per sample.\n\n"
                                  "ImpedanceController(params) validates (ValueError on bad params) and resets.")
      .def(py::init([](const ImpedanceParams& p) {
             ImpedanceController c;
             c.configure(p);
             return c;
           }),
           py::arg("params"), "params: ImpedanceParams; raises ValueError with the C++ message on a bad one.")
      .def("configure", &ImpedanceController::configure, py::arg("params"),
           "Validates and stores `params`, then resets; raises ValueError on bad ones.")
      .def("reset", &ImpedanceController::reset, py::arg("f_initial") = 0.0,
           "Restarts from rest with the NTD at f_initial [N] (the force at start; 0 before contact).")
      .def("step", &ImpedanceController::step, py::arg("f_desired"), py::arg("f_measured"),
           "One control sample: f_desired f_d(k) [N], f_measured f_m(k) [N]. Returns Status.ok, or a fault\n"
           "with the previous command offset held (never raises).")
      .def(
          "run",
          [](ImpedanceController& c, const Series& f_desired, const Series& f_measured,
             const std::vector<std::string>& outputs) {
            // the outputs asked for, allocated with the GIL held (status always)
            require_same_1d(f_desired, f_measured, "ImpedanceController.run");
            const auto n = static_cast<std::size_t>(f_desired.shape(0));
            py::dict result;
            double* out[std::size(kRunOutputs)] = {};
            for (const auto& name : outputs) {
              const auto* it = std::find(std::begin(kRunOutputs), std::end(kRunOutputs), name);
              if (it == std::end(kRunOutputs))
                throw py::value_error(fmt::format("ImpedanceController.run: outputs: unknown series '{}' (known: {})",
                                                  name, fmt::join(kRunOutputs, ", ")));
              py::array_t<double> a(n);
              out[it - std::begin(kRunOutputs)] = a.mutable_data();
              result[name.c_str()] = a;
            }
            py::array_t<std::uint8_t> status(n);
            result["status"] = status;
            const double* fd = f_desired.data();
            const double* fm = f_measured.data();
            std::uint8_t* st = status.mutable_data();
            // the loop over step on this call's copy of the controller, without the GIL: no other
            // thread sees it half-way, and Ctrl-C stops it (the controller then unchanged)
            ImpedanceController local = c;
            SignalCheck signals;
            {
              py::gil_scoped_release release;
              for (std::size_t k = 0; k < n; ++k) {
                if (k % SignalCheck::kPollSamples == 0 && signals.interrupted()) break;
                st[k] = static_cast<std::uint8_t>(local.step(fd[k], fm[k]));
                const ImpedanceState& s = local.state();
                const double values[] = {s.dx, s.dx_rate, s.gamma, s.f_reference, s.error, s.delta_b};
                for (std::size_t j = 0; j < std::size(values); ++j)
                  if (out[j]) out[j][k] = values[j];
              }
            }
            // the state the series ended in, committed with the GIL
            signals.raise_if_interrupted();
            c = local;
            return result;
          },
          py::arg("f_desired"), py::arg("f_measured"),
          py::arg("outputs") = std::vector<std::string>(std::begin(kRunOutputs), std::end(kRunOutputs)),
          "step() over whole series, for offline studies: f_desired [N] and f_measured [N], 1-D and equally long.\n"
          "Continues from the controller's state (call reset() first for a fresh run), the GIL released:\n"
          "the loop runs on a copy, committed at the end (two threads at once each start from the same\n"
          "state); Ctrl-C raises KeyboardInterrupt within about 0.1 s and leaves the controller unchanged.\n"
          "Returns a dict of 1-D arrays, one value per sample after its step: of `outputs` (default all) dx [m],\n"
          "dx_rate [m/s], gamma [m/s], f_reference [N], error [N], delta_b [N*s/m] (float64), and always\n"
          "status (uint8, int(Status)).")
      .def_property_readonly("command_offset", &ImpedanceController::command_offset,
                             "the command offset delta x(k) to add to the reference path [m]")
      .def_property_readonly("state", &ImpedanceController::state, "the state after the last step (a copy)")
      .def_property_readonly("params", &ImpedanceController::params, "the configured parameters (a copy)")
      .def_property_readonly("configured", &ImpedanceController::configured, "True after a successful configure");
}

void bind_ntd(py::module_& m) {
  // r and h as the law's schema gives them; the differentiator alone takes any ts > 0
  const std::string ntd_doc =
      fmt::format("r: {}; h: {}; ts: sample time [s], > 0.\nRaises ValueError naming the field on a bad one.",
                  parameter_doc(spec_of(law_parameter("r")), ""), parameter_doc(spec_of(law_parameter("h")), ""));
  py::class_<TrackingDifferentiator>(m, "TrackingDifferentiator",
                                     "Han's nonlinear tracking differentiator (paper Eq. 1-4): smooths a step in the\n"
                                     "desired force into a time-optimal, overshoot-free reference.")
      .def(py::init([](double r, double h, double ts) {
             TrackingDifferentiator t;
             t.configure({r, h, ts});
             return t;
           }),
           py::kw_only(), py::arg("r") = law_parameter("r").default_value(),
           py::arg("h") = law_parameter("h").default_value(), py::arg("ts") = kSampleTimeParameter.default_value(),
           ntd_doc.c_str())
      .def("reset", &TrackingDifferentiator::reset, py::arg("x1") = 0.0, "Restarts at rest at x1 [N].")
      .def("update", &TrackingDifferentiator::update, py::arg("v0"),
           "Advances one sample towards v0 [N]; a non-finite v0 leaves the state and returns non_finite_input.")
      .def(
          "run",
          [](TrackingDifferentiator& t, const Series& v0) {
            // the reference and its rate per sample, the loop without the GIL
            if (v0.ndim() != 1) throw py::value_error("TrackingDifferentiator.run: v0 must be a 1-D array");
            const auto n = static_cast<std::size_t>(v0.shape(0));
            py::array_t<double> x1(n), x2(n);
            py::array_t<std::uint8_t> status(n);
            const double* in = v0.data();
            double *p1 = x1.mutable_data(), *p2 = x2.mutable_data();
            std::uint8_t* st = status.mutable_data();
            // on this call's copy, committed with the GIL at the end; Ctrl-C leaves `t` unchanged
            TrackingDifferentiator local = t;
            SignalCheck signals;
            {
              py::gil_scoped_release release;
              for (std::size_t k = 0; k < n; ++k) {
                if (k % SignalCheck::kPollSamples == 0 && signals.interrupted()) break;
                st[k] = static_cast<std::uint8_t>(local.update(in[k]));
                p1[k] = local.reference(), p2[k] = local.reference_rate();
              }
            }
            signals.raise_if_interrupted();
            t = local;
            return std::make_tuple(x1, x2, status);
          },
          py::arg("v0"),
          "update() over a 1-D series v0 [N]; returns (x1 reference [N], x2 its rate [N/s], status uint8).\n"
          "The GIL released, on a copy committed at the end; Ctrl-C raises KeyboardInterrupt.")
      .def_property_readonly("reference", &TrackingDifferentiator::reference, "the reference f_r [N]")
      .def_property_readonly("reference_rate", &TrackingDifferentiator::reference_rate, "its derivative [N/s]");
  m.def("fhan", py::overload_cast<double, double, double, double>(&fhan), py::arg("x1"), py::arg("x2"), py::arg("r"),
        py::arg("h"),
        "Han's fhan(x1 tracking error [N], x2 derivative [N/s], r bound [N/s^2], h filter factor [s]) [N/s^2].");
}

std::string metrics_repr(const StepMetrics& s) {
  return fmt::format(
      "StepMetrics(step_time={}, f_desired={}, peak={}, overshoot_pct={}, settled={}, settling_time={}, "
      "max_abs_error={}, rms_error={}, mean_error={}, disturbance_peak_pct={})",
      s.step_time, s.f_desired, s.peak, s.overshoot_pct, py_bool(s.settled), s.settling_time, s.max_abs_error,
      s.rms_error, s.mean_error, s.disturbance_peak_pct);
}

void bind_metrics(py::module_& m) {
  // dataclass-like: attributes, a repr and asdict()
  py::class_<StepMetrics>(m, "StepMetrics", "Metrics of one step of the desired force (on the true contact force).")
      .def_readonly("step_time", &StepMetrics::step_time, "time of the step [s]")
      .def_readonly("window_end", &StepMetrics::window_end, "end of the step's window [s]")
      .def_readonly("f_initial", &StepMetrics::f_initial, "desired force before the step [N]")
      .def_readonly("f_desired", &StepMetrics::f_desired, "desired force after the step [N]")
      .def_readonly("disturbance_start", &StepMetrics::disturbance_start,
                    "time a disturbance of the plant begins inside the window [s]; NaN if none")
      .def_readonly("peak", &StepMetrics::peak, "extreme force in the step's direction before a disturbance [N]")
      .def_readonly("overshoot_pct", &StepMetrics::overshoot_pct, "max(0, (peak - f_d)/(f_d - f_0)) * 100 [%]")
      .def_readonly("disturbance_peak_pct", &StepMetrics::disturbance_peak_pct,
                    "the same figure after disturbance_start [%]; NaN without a disturbance")
      .def_readonly("settled", &StepMetrics::settled, "the force ends the window inside the band")
      .def_readonly("settling_time", &StepMetrics::settling_time, "time after the step to stay in the band [s]; NaN")
      .def_readonly("steady_start", &StepMetrics::steady_start, "start of the steady window [s]")
      .def_readonly("max_abs_error", &StepMetrics::max_abs_error, "max |f - f_d| over the steady window [N]")
      .def_readonly("rms_error", &StepMetrics::rms_error, "RMS of f - f_d over the steady window [N]")
      .def_readonly("mean_error", &StepMetrics::mean_error, "mean of f - f_d over the steady window [N]")
      .def_readonly("steady_samples", &StepMetrics::steady_samples, "samples in the steady window")
      .def("__repr__", &metrics_repr)
      .def(
          "asdict",
          [](const StepMetrics& s) {
            py::dict d;
            d["step_time"] = s.step_time, d["window_end"] = s.window_end, d["f_initial"] = s.f_initial;
            d["f_desired"] = s.f_desired, d["peak"] = s.peak, d["overshoot_pct"] = s.overshoot_pct;
            d["settled"] = s.settled, d["settling_time"] = s.settling_time, d["steady_start"] = s.steady_start;
            d["max_abs_error"] = s.max_abs_error, d["rms_error"] = s.rms_error, d["mean_error"] = s.mean_error;
            d["steady_samples"] = s.steady_samples, d["disturbance_start"] = s.disturbance_start;
            d["disturbance_peak_pct"] = s.disturbance_peak_pct;
            return d;
          },
          "The fields as a dict, like dataclasses.asdict.");
  m.def(
      "measure_step",
      [](const Series& t, const Series& f, double step_time, double window_end, double f_initial, double f_desired,
         double band, double disturbance_start) {
        if (t.ndim() != 1 || f.ndim() != 1 || t.shape(0) != f.shape(0))
          throw py::value_error("measure_step: t and f must be 1-D arrays of equal length");
        MetricsOptions o;
        o.band = band;
        o.validate();
        return measure_step({t.data(), static_cast<std::size_t>(t.size())},
                            {f.data(), static_cast<std::size_t>(f.size())}, step_time, window_end, f_initial, f_desired,
                            o, disturbance_start);
      },
      py::arg("t"), py::arg("f"), py::arg("step_time"), py::arg("window_end"), py::arg("f_initial"), py::arg("f_desired"),
      py::arg("band") = 0.2, py::arg("disturbance_start") = std::numeric_limits<double>::infinity(),
      "Metrics of one step: t [s] and f [N] 1-D series, the step at step_time [s], its window up to\n"
      "window_end [s], from f_initial [N] to f_desired [N], settling band +-band [N]. A disturbance\n"
      "starting inside the window at disturbance_start [s] ends the part the overshoot is taken over.");
}

std::optional<std::pair<double, double>> interval(const std::optional<StiffnessInterval>& i) {
  if (!i) return std::nullopt;
  return std::make_pair(i->lo, i->hi);
}

void bind_stability(py::module_& m) {
  // the loop around the controller
  py::class_<LoopPlant> loop(m, "LoopPlant",
                             "The loop around the controller, as the stability analysis sees it; LoopPlant(**fields).");
  loop.def(kwargs_init<LoopPlant>("LoopPlant"),
           "Sets the fields given by keyword and validates them (ValueError with the C++ message).")
      .def_readwrite("robot_second_order", &LoopPlant::robot_second_order, "robot: ideal or second-order lag")
      .def_readwrite("robot_delay_samples", &LoopPlant::robot_delay_samples, "command delay [samples]; >= 0")
      .def_readwrite("sensor_delay_samples", &LoopPlant::sensor_delay_samples, "sensor delay [samples]; >= 0");
  // the fields the plant's schema describes: their docstrings from it
  loop.def_readwrite("stiffness", &LoopPlant::stiffness, plant_doc(sim::kEnvironmentParameters, "stiffness").c_str())
      .def_readwrite("damping", &LoopPlant::damping, plant_doc(sim::kEnvironmentParameters, "damping").c_str())
      .def_readwrite("robot_natural_frequency_hz", &LoopPlant::robot_natural_frequency_hz,
                     plant_doc(sim::kPositionLoopParameters, "natural_frequency_hz").c_str())
      .def_readwrite("robot_damping_ratio", &LoopPlant::robot_damping_ratio,
                     plant_doc(sim::kPositionLoopParameters, "damping_ratio").c_str())
      .def_readwrite("robot_velocity_feedforward", &LoopPlant::robot_velocity_feedforward,
                     plant_doc(sim::kPositionLoopParameters, "velocity_feedforward").c_str())
      .def_readwrite("sensor_cutoff_hz", &LoopPlant::sensor_cutoff_hz,
                     plant_doc(sim::kSensorParameters, "cutoff_hz").c_str())
      .def_readwrite("tool_mass", &LoopPlant::tool_mass, plant_doc(kLoopPlantParameters, "plant.tool_mass").c_str());

  py::class_<StabilityVerdict>(m, "StabilityVerdict", "The exact discrete verdict on one configuration.")
      .def_readonly("stable", &StabilityVerdict::stable, "spectral radius < 1")
      .def_readonly("spectral_radius", &StabilityVerdict::spectral_radius, "largest |eigenvalue| of the loop [-]")
      .def_readonly("states", &StabilityVerdict::states, "size of the loop's state")
      .def_readonly("dominant_pole", &StabilityVerdict::dominant_pole, "eigenvalue of largest magnitude (z)")
      .def_readonly("dominant_damping_ratio", &StabilityVerdict::dominant_damping_ratio, "its damping ratio [-]")
      .def_readonly("dominant_frequency_hz", &StabilityVerdict::dominant_frequency_hz, "its frequency [Hz]")
      .def_readonly("least_damping_ratio", &StabilityVerdict::least_damping_ratio, "least-damped pole's ratio [-]")
      .def_readonly("least_damped_frequency_hz", &StabilityVerdict::least_damped_frequency_hz, "its frequency [Hz]")
      .def_readonly("slowest_time_constant_s", &StabilityVerdict::slowest_time_constant_s, "slowest mode [s]")
      .def_property_readonly(
          "poles",
          [](const StabilityVerdict& v) {
            // the first `states` eigenvalues, as a complex array
            const auto n = static_cast<std::size_t>(std::max(v.states, 0));
            py::array_t<std::complex<double>> a(n);
            std::copy(v.poles.begin(), v.poles.begin() + static_cast<std::ptrdiff_t>(n), a.mutable_data());
            return a;
          },
          "every eigenvalue of the loop (complex128, `states` of them; z-plane)");

  py::class_<RouthVerdict>(m, "RouthVerdict", "The paper's continuous approximation judged by Routh's criterion.")
      .def_readonly("stable", &RouthVerdict::stable, "all coefficients and the first Routh column positive")
      .def_readonly("degree", &RouthVerdict::degree, "degree of the characteristic polynomial")
      .def_property_readonly(
          "coefficients",
          [](const RouthVerdict& r) { return copy(std::vector<double>(r.coefficients, r.coefficients + r.degree + 1)); },
          "a_n ... a_0, highest power first")
      .def_property_readonly(
          "first_column",
          [](const RouthVerdict& r) { return copy(std::vector<double>(r.first_column, r.first_column + r.degree + 1)); },
          "the Routh array's first column");

  m.def(
      "analyze_stability",
      [](ImpedanceParams p, LoopPlant l) {
        // copies made with the GIL: another thread may change the Python objects meanwhile
        p.validate();
        l.validate();
        py::gil_scoped_release release;
        return analyze_stability(p, l);
      },
      py::arg("params"), py::arg("loop"),
      "The exact discrete verdict of `params` (ImpedanceParams) in `loop` (LoopPlant), at params.ts [s].");
  m.def(
      "paper_routh_verdict",
      [](const ImpedanceParams& p, double stiffness) {
        p.validate();
        return paper_routh_verdict(p, stiffness);
      },
      py::arg("params"), py::arg("stiffness"), "The paper's Routh verdict on contact stiffness k_e [N/m].");
  m.def(
      "stiffness_margin",
      [](ImpedanceParams p, LoopPlant l, double lo, double hi, int grid) {
        // copies made with the GIL, as analyze_stability's
        p.validate();
        l.validate();
        py::gil_scoped_release release;
        return interval(stiffness_margin(p, l, lo, hi, grid));
      },
      py::arg("params"), py::arg("loop"), py::arg("lo") = 10.0, py::arg("hi") = 1e6, py::arg("grid") = 200,
      "The stable interval (lo, hi) of contact stiffness [N/m] within [lo, hi] [N/m] (the one holding\n"
      "loop.stiffness when that is stable), searched on `grid` log points; None when none is stable.");
  m.def(
      "largest_stable_sigma",
      [](ImpedanceParams p, LoopPlant l) {
        // copies made with the GIL, as analyze_stability's
        p.validate();
        l.validate();
        py::gil_scoped_release release;
        return largest_stable_sigma(p, l);
      },
      py::arg("params"), py::arg("loop"), "The largest stable sigma in (0, params.sigma] [-], or None.");
}

}  // namespace

std::optional<std::pair<double, double>> stiffness_interval(const std::optional<StiffnessInterval>& i) {
  return interval(i);
}

void bind_laws(py::module_& m) {
  bind_enums(m);
  bind_params(m);
  bind_controller(m);
  bind_ntd(m);
  bind_metrics(m);
  bind_stability(m);
}

}  // namespace grindforce::python
