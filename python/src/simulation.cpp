// Scenarios, the simulator, comparisons and a scenario's stability report, bound from sim/.

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/stability_report.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::python {
namespace {

// one run of simulate(): the trace, its step metrics and what ran; `mutex` is held by the run that
// fills the trace (taken without the GIL), so two threads never write one Trace at once
struct Run {
  sim::Trace trace;
  std::vector<StepMetrics> steps;
  std::string scenario;
  std::string controller;
  std::timed_mutex mutex;
};

// a configured simulation with what it runs, for evaluate() and the trace's names; its plant,
// sensor and controller are one run's state, so `mutex` (taken without the GIL) serialises runs
struct Simulation {
  Simulation(const sim::Scenario& s, const sim::ControllerSpec& c) : scenario(s), controller(c.name), simulation(s, c) {}
  sim::Scenario scenario;
  std::string controller;
  sim::Simulation simulation;
  std::timed_mutex mutex;
};

// `work(signals)` without the GIL, its simulations stoppable by Ctrl-C: a run a signal handler
// stopped raises that handler's exception (KeyboardInterrupt) once the GIL is back
template <typename Work>
auto interruptible(Work&& work) -> decltype(work(std::declval<SignalCheck&>())) {
  SignalCheck signals;
  try {
    py::gil_scoped_release release;
    const sim::CancelScope scope(signals.hook());
    return work(signals);
  } catch (const sim::Cancelled&) {
    signals.raise_if_interrupted();
    throw;
  }
}

// `mutex` locked (without the GIL), Ctrl-C still heard while another thread's run holds it
std::unique_lock<std::timed_mutex> lock_interruptible(std::timed_mutex& mutex, SignalCheck& signals) {
  std::unique_lock<std::timed_mutex> lock(mutex, std::defer_lock);
  while (!lock.try_lock_for(SignalCheck::kInterval))
    if (signals.interrupted()) throw sim::Cancelled("Simulation.run: interrupted waiting for another thread's run");
  return lock;
}

// a str as UTF-8; one holding a surrogate (os.fsdecode leaves them for bytes that are not UTF-8)
// has no UTF-8 form and raises naming `what`, the text and the character
std::string utf8_of(const py::str& text, const std::string& what) {
  py::ssize_t size = 0;
  if (const char* utf8 = PyUnicode_AsUTF8AndSize(text.ptr(), &size)) return {utf8, static_cast<std::size_t>(size)};
  // the UnicodeEncodeError's start is the first character that has no UTF-8 form
  const py::error_already_set error;
  const auto index = py::cast<py::ssize_t>(error.value().attr("start"));
  const auto code = py::cast<long>(py::module_::import("builtins").attr("ord")(text[py::int_(index)]));
  throw py::value_error(
      fmt::format("{}: {} is not UTF-8 text: the character U+{:04X} at index {} is a surrogate "
                  "(os.fsdecode leaves them for bytes that are not UTF-8); grindforce takes text "
                  "as UTF-8",
                  what, py::cast<std::string>(py::repr(text)), code, index));
}

// a scenario's name or path as UTF-8 text: a str, bytes or os.PathLike; anything else, or bytes
// (or a str from os.fsdecode) that are not UTF-8, raise naming the argument
std::string utf8_argument(const py::handle& value, const std::string& what) {
  // a path-like object as its str or bytes
  py::object text = py::reinterpret_borrow<py::object>(value);
  if (!py::isinstance<py::str>(text) && !py::isinstance<py::bytes>(text)) {
    if (!py::hasattr(text, "__fspath__"))
      throw py::type_error(fmt::format("{}: expected a str, bytes or os.PathLike, got {}", what,
                                       py::cast<std::string>(py::str(py::type::of(text).attr("__name__")))));
    text = py::module_::import("os").attr("fspath")(text);
  }
  if (py::isinstance<py::str>(text)) return utf8_of(text, what);
  // bytes as they are, if they are UTF-8
  std::string bytes = py::cast<std::string>(text);
  if (const auto at = utf8_error(bytes))
    throw py::value_error(
        fmt::format("{}: {} is not UTF-8 text (byte 0x{:02x} at offset {}); grindforce takes "
                    "scenario names and paths as UTF-8",
                    what, py::cast<std::string>(py::repr(text)), static_cast<unsigned char>(bytes[*at]), *at));
  return bytes;
}

// why a scenario file is not UTF-8 text: its first bad byte by line and column, or std::nullopt
// (read no further than the loader reads, kMaxScenarioBytes)
std::optional<std::string> file_not_utf8(const std::string& path) {
  // a regular file only: a pipe or a device read twice would block or give other bytes
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  std::string text(sim::kMaxScenarioBytes, '\0');
  file.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(file.gcount()));
  const auto at = utf8_error(text);
  if (!at) return std::nullopt;
  // a sequence cut by the end of what was read is no error of the file
  if (text.size() == sim::kMaxScenarioBytes && *at + 4 > text.size()) return std::nullopt;
  // its line and column, 1-based (the column in bytes)
  const std::size_t newline = *at == 0 ? std::string::npos : text.rfind('\n', *at - 1);
  const std::size_t column = *at - (newline == std::string::npos ? 0 : newline + 1) + 1;
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(*at), '\n');
  return fmt::format(
      "{}: the file is not UTF-8 text: byte 0x{:02x} at line {}, column {} (a scenario is YAML, "
      "which is UTF-8; save the file as UTF-8)",
      path, static_cast<unsigned char>(text[*at]), line, column);
}

// every text of a loaded scenario is UTF-8 (so Python can show it)
bool scenario_text_is_utf8(const sim::Scenario& s) {
  for (const std::string* text : {&s.name, &s.description, &s.source})
    if (utf8_error(*text)) return false;
  for (const auto& c : s.controllers)
    if (utf8_error(c.name)) return false;
  return true;
}

// load_scenario() with a file that is not UTF-8 named as such: the loader's own message when that
// is text, else (its message quotes the file's bytes, or a loaded name would) where the bad byte is
sim::Scenario load_utf8_scenario(const std::string& name_or_path, const std::vector<sim::Override>& overrides) {
  const bool file = !sim::builtin_scenario_text(name_or_path);
  std::optional<sim::Scenario> loaded;
  try {
    loaded = sim::load_scenario(name_or_path, overrides);
  } catch (const std::invalid_argument& e) {
    if (file && utf8_error(e.what()))
      if (const auto why = file_not_utf8(name_or_path)) throw py::value_error(*why);
    throw;
  }
  if (!scenario_text_is_utf8(*loaded)) {
    if (const auto why = file_not_utf8(name_or_path)) throw py::value_error(*why);
    throw py::value_error(
        fmt::format("{}: the scenario's name, description or a controller's name is not UTF-8", name_or_path));
  }
  return std::move(*loaded);
}

// a dict of overrides as `--set KEY=VALUE` would give them: each value as YAML text
std::vector<sim::Override> overrides_from(const py::dict& overrides) {
  std::vector<sim::Override> out;
  for (const auto& [key, value] : overrides) {
    sim::Override o{utf8_of(py::str(key), "load_scenario: an override's key"), {}};
    // bool before int (a Python bool is an int); a float by its shortest round-trip repr
    if (py::isinstance<py::bool_>(value)) o.value = py::cast<bool>(value) ? "true" : "false";
    else if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value))
      o.value = py::cast<std::string>(py::repr(value));
    else if (py::isinstance<py::str>(value))
      o.value = utf8_of(py::reinterpret_borrow<py::str>(value), fmt::format("load_scenario: override '{}'", o.key));
    else
      throw py::type_error(
          fmt::format("load_scenario: override '{}' must be a bool, int, float or str (YAML text)", o.key));
    out.push_back(std::move(o));
  }
  return out;
}

// the controller a call names: None (the scenario's last, as the command line), a name, a
// ControllerSpec or ImpedanceParams (run as controller "custom")
sim::ControllerSpec pick(const sim::Scenario& s, const py::object& controller) {
  if (controller.is_none()) return s.controllers.back();
  if (py::isinstance<py::str>(controller)) {
    const auto name = py::cast<std::string>(controller);
    if (const auto* c = s.find_controller(name)) return *c;
    std::string names;
    for (const auto& c : s.controllers) names += (names.empty() ? "" : ", ") + c.name;
    throw py::value_error(fmt::format("{}: no controller '{}' in this scenario (it has: {})",
                                      s.source == "built-in" ? s.name : s.source, name, names));
  }
  if (py::isinstance<sim::ControllerSpec>(controller)) return py::cast<sim::ControllerSpec>(controller);
  if (py::isinstance<ImpedanceParams>(controller)) {
    sim::ControllerSpec c{"custom", py::cast<ImpedanceParams>(controller), {}};
    c.params.validate("controllers.custom");
    return c;
  }
  throw py::type_error("controller: expected None, a controller name, a ControllerSpec or ImpedanceParams");
}

// refuses an unstable loop as the command line does, unless allowed
void check_stable(const sim::Scenario& s, const sim::ControllerSpec& c, bool allow_unstable) {
  if (allow_unstable) return;
  if (const auto refusal = sim::stability_refusal(s, c)) throw std::invalid_argument(*refusal);
}

void bind_scenario(py::module_& m) {
  py::class_<sim::ControllerSpec>(m, "ControllerSpec", "One controller of a scenario: a name and its parameters.")
      .def(py::init([](std::string name, const ImpedanceParams& params) {
             params.validate("controllers." + name);
             return sim::ControllerSpec{std::move(name), params, {}};
           }),
           py::arg("name"), py::arg("params"), "name: the controller's name; params: ImpedanceParams (validated).")
      .def_readonly("name", &sim::ControllerSpec::name, "key under `controllers`")
      .def_readonly("params", &sim::ControllerSpec::params, "its law and parameters (ImpedanceParams)")
      .def_property_readonly(
          "paper_overshoot_pct", [](const sim::ControllerSpec& c) { return c.paper.overshoot_pct; },
          "the paper's overshoot per step [%]")
      .def_property_readonly(
          "paper_error_N", [](const sim::ControllerSpec& c) { return c.paper.error_N; },
          "the paper's force error per step [N]")
      .def("__repr__", [](const sim::ControllerSpec& c) {
        return fmt::format("ControllerSpec(name='{}', law={})", c.name, to_string(c.params.law));
      });

  py::class_<sim::Scenario>(m, "Scenario", "A loaded, validated simulation scenario (load_scenario).")
      .def_readonly("name", &sim::Scenario::name, "scenario name, e.g. 'paper-6.1-flat'")
      .def_readonly("description", &sim::Scenario::description, "what it reproduces")
      .def_readonly("source", &sim::Scenario::source, "'built-in' or the file's path")
      .def_readonly("duration", &sim::Scenario::duration, "simulated time [s]")
      .def_readonly("sample_time", &sim::Scenario::sample_time, "control period ts [s]")
      .def_readonly("seed", &sim::Scenario::seed, "seed of the sensor noise")
      .def_readonly("controllers", &sim::Scenario::controllers, "the controllers compared, in file order")
      .def_property_readonly("samples", &sim::Scenario::samples, "number of samples of a run")
      .def_property_readonly(
          "plant_model", [](const sim::Scenario& s) { return std::string(sim::plant_traits(s.plant.model).name); },
          "the plant's name in the plant table (`plant.model`): '1d' (the 1-D plant), 'panda' (the arm in\n"
          "MuJoCo), ...")
      .def_property_readonly(
          "stiffness", [](const sim::Scenario& s) { return s.plant.environment.stiffness; },
          "nominal contact stiffness plant.environment.stiffness [N/m]")
      .def_property_readonly(
          "controller_names",
          [](const sim::Scenario& s) {
            std::vector<std::string> names;
            for (const auto& c : s.controllers) names.push_back(c.name);
            return names;
          },
          "the controllers' names")
      .def("__repr__", [](const sim::Scenario& s) {
        return fmt::format("Scenario('{}', source='{}', duration={} s, {} controllers)", s.name, s.source, s.duration,
                           s.controllers.size());
      });

  m.def("builtin_scenario_names", &sim::builtin_scenario_names, "Names of the built-in scenarios.");
  m.def(
      "load_scenario",
      [](const py::object& name_or_path, const py::dict& overrides) {
        const std::string text = utf8_argument(name_or_path, "load_scenario: name_or_path");
        return load_utf8_scenario(text, overrides_from(overrides));
      },
      py::arg("name_or_path"), py::arg("overrides") = py::dict(),
      "A built-in scenario by name, or a YAML file by path (str, bytes or os.PathLike; UTF-8), with\n"
      "`overrides` applied like --set:\n"
      "{'controllers.dpavic.sigma': 0.004, 'plant.environment.stiffness': 5000.0} (values as the\n"
      "scenario's units: SI). Raises ValueError '<source>: key '<key>': <problem>' on any error.");
}

void bind_trace(py::module_& m) {
  // every column of trace.csv as a read-only view on the run's own vectors
  py::class_<Run> c(m, "Trace",
                    "The samples of one run (simulate()): one read-only float64 array per column of trace.csv\n"
                    "(zero copy: views on the C++ vectors, kept alive by this object), SI units.");
  const auto column = [&c](const char* name, std::vector<double> sim::Trace::*field, const char* doc) {
    c.def_property_readonly(
        name,
        [field](py::object self) {
          const Run& r = py::cast<const Run&>(self);
          return view((r.trace.*field).data(), (r.trace.*field).size(), self);
        },
        doc);
  };
  column("t", &sim::Trace::t, "time [s]");
  column("f_desired", &sim::Trace::f_desired, "desired force f_d [N]");
  column("f_reference", &sim::Trace::f_reference, "reference force f_r (NTD output) [N]");
  column("f_measured", &sim::Trace::f_measured, "measured force f_m [N]");
  column("f_contact", &sim::Trace::f_contact, "true contact force f_e [N]");
  column("x_reference", &sim::Trace::x_reference, "reference position x_r [m]");
  column("x_command", &sim::Trace::x_command, "commanded position x_c [m]");
  column("dx", &sim::Trace::dx, "compensation displacement delta x [m]");
  column("gamma", &sim::Trace::gamma, "adaptation state Gamma [m/s]");
  column("delta_b", &sim::Trace::delta_b, "logged damping change Delta b [N*s/m] (not in trace.csv)");
  // the arm's samples as (N, 7) strided views
  const auto arm = [&c](const char* name, std::size_t offset, const char* doc) {
    c.def_property_readonly(
        name,
        [offset](py::object self) -> py::array_t<double> {
          const Run& r = py::cast<const Run&>(self);
          if (r.trace.arm.empty()) return py::array_t<double>(std::vector<py::ssize_t>{0, 7});
          const auto* base = reinterpret_cast<const char*>(r.trace.arm.data()) + offset;
          return view2d(reinterpret_cast<const double*>(base), r.trace.arm.size(), 7, sizeof(sim::ArmSample), self);
        },
        doc);
  };
  arm("arm_q", offsetof(sim::ArmSample, q), "the arm's joint positions (N, 7) [rad] (plant.model: panda; else (0, 7))");
  arm("arm_qd", offsetof(sim::ArmSample, qd), "joint velocities (N, 7) [rad/s]");
  arm("arm_tau", offsetof(sim::ArmSample, tau), "commanded joint torques (N, 7) [N*m]");
  arm("arm_tool", offsetof(sim::ArmSample, tool), "tool disc centre x, y, z [m] and orientation w, x, y, z (N, 7)");
  c.def_property_readonly(
       "columns",
       [](py::object self) {
         py::dict d;
         for (const char* n :
              {"t", "f_desired", "f_reference", "f_measured", "f_contact", "x_reference", "x_command", "dx", "gamma"})
           d[n] = self.attr(n);
         return d;
       },
       "trace.csv's nine columns, in its order, as a dict of arrays")
      .def_readonly("steps", &Run::steps, "metrics of every desired-force step (list of StepMetrics)")
      .def_property_readonly(
          "metrics", [](const Run& r) { return r.steps.front(); }, "metrics of the first step (StepMetrics)")
      .def_property_readonly(
          "faults", [](const Run& r) { return r.trace.faults; }, "samples whose control step reported a fault")
      .def_property_readonly(
          "saturations", [](const Run& r) { return r.trace.saturations; }, "saturated physics steps (panda)")
      .def_readonly("scenario", &Run::scenario, "the scenario's name")
      .def_readonly("controller", &Run::controller, "the controller's name")
      .def("__len__", [](const Run& r) { return r.trace.size(); })
      .def(
          "to_csv",
          [](const Run& r) {
            std::string csv;
            sim::append_trace_csv(r.trace, csv);
            return csv;
          },
          "trace.csv's text, exactly as the command line writes it")
      .def("__repr__", [](const Run& r) {
        return fmt::format("Trace('{}' / '{}', {} samples, overshoot {:.3f} %, {} faults)", r.scenario, r.controller,
                           r.trace.size(), r.steps.front().overshoot_pct, r.trace.faults);
      });

  // one controller configured once, run any number of times (into the same Trace, as in C++)
  py::class_<Simulation>(m, "Simulation",
                         "One controller of a scenario on the plant: configured once, then run any number of times.\n\n"
                         "Simulation(scenario, controller=None, allow_unstable=False) takes the controller as\n"
                         "simulate() does and raises ValueError on a bad or (unless allowed) unstable one.")
      .def(py::init([](sim::Scenario s, const py::object& controller, bool allow_unstable) {
             // the scenario is this call's copy (made with the GIL): no other thread changes it
             const sim::ControllerSpec spec = pick(s, controller);
             py::gil_scoped_release release;
             check_stable(s, spec, allow_unstable);
             return std::make_unique<Simulation>(s, spec);
           }),
           py::arg("scenario"), py::arg("controller") = py::none(), py::arg("allow_unstable") = false)
      .def(
          "run",
          [](Simulation& self, py::object trace) -> py::object {
            // a new Trace, or the given one's memory reused without reallocating (its views see the new run)
            if (trace.is_none()) trace = py::cast(std::make_unique<Run>());
            Run& run = py::cast<Run&>(trace);
            // one run at a time of this simulation and into this trace, the locks taken without the GIL
            // (the simulation's lock always before the trace's, so no two threads wait on each other in a cycle)
            auto steps = interruptible([&self, &run](SignalCheck& signals) {
              const auto simulation_lock = lock_interruptible(self.mutex, signals);
              const auto trace_lock = lock_interruptible(run.mutex, signals);
              const std::size_t n = self.scenario.samples();
              const bool fresh = run.trace.t.empty();
              const bool with_arm = sim::plant_traits(self.scenario.plant.model).arm;
              if (!fresh && (run.trace.size() != n || (with_arm && run.trace.arm.size() != n)))
                throw py::value_error(
                    fmt::format("Simulation.run: trace has {} samples, this scenario's run {}: reuse a "
                                "Trace of this Simulation, or pass none",
                                run.trace.size(), n));
              self.simulation.run(run.trace);
              return sim::evaluate(self.scenario, run.trace);
            });
            // what Python reads of the Trace, written with the GIL
            run.steps = std::move(steps);
            run.scenario = self.scenario.name, run.controller = self.controller;
            return trace;
          },
          py::arg("trace") = py::none(),
          "Runs the scenario from rest and returns its Trace: a new one, or `trace` (a Trace of this\n"
          "Simulation) refilled in place without allocating, as C++ Simulation::run does: arrays already\n"
          "taken from it then show the new run. Deterministic; the GIL is released. Calls from several\n"
          "threads on one Simulation (or into one Trace) run one after another, each trace as a lone run's.\n"
          "Ctrl-C raises KeyboardInterrupt within about 0.1 s; a reused `trace` then holds a partial run.");

  m.def(
      "simulate",
      [](sim::Scenario s, const py::object& controller, bool allow_unstable) {
        // the scenario is this call's copy (made with the GIL), the simulation its own
        sim::ControllerSpec spec = pick(s, controller);
        auto run = std::make_unique<Run>();
        run->scenario = s.name, run->controller = spec.name;
        // the run, without the GIL: a thread pool runs many at once
        run->steps = interruptible([&](SignalCheck&) {
          check_stable(s, spec, allow_unstable);
          sim::Simulation simulation(s, spec);
          simulation.run(run->trace);
          return sim::evaluate(s, run->trace);
        });
        return run;
      },
      py::arg("scenario"), py::arg("controller") = py::none(), py::arg("allow_unstable") = false,
      "Runs one controller of `scenario` (Scenario) and returns its Trace, as `grindforce simulate`.\n\n"
      "controller: None (the scenario's last, as the command line), a controller's name, a ControllerSpec\n"
      "or ImpedanceParams (run as 'custom'). allow_unstable: run even if the exact stability test fails\n"
      "(else ValueError with the verdict and the nearest stable change). The GIL is released; Ctrl-C\n"
      "raises KeyboardInterrupt within about 0.1 s.");
}

void bind_compare(py::module_& m) {
  py::class_<sim::ComparisonRow>(m, "ComparisonRow", "One row of compare.csv: one controller on one step.")
      .def_readonly("scenario", &sim::ComparisonRow::scenario, "scenario name")
      .def_readonly("controller", &sim::ComparisonRow::controller, "controller name ('name@Ts' for a later step)")
      .def_readonly("metrics", &sim::ComparisonRow::metrics, "what we measured (StepMetrics)")
      .def_readonly("faults", &sim::ComparisonRow::faults, "faulty control samples in the run")
      .def_readonly("paper_overshoot_pct", &sim::ComparisonRow::paper_overshoot_pct, "the paper's [%], or None")
      .def_readonly("paper_error_N", &sim::ComparisonRow::paper_error_N, "the paper's [N], or None")
      .def_property_readonly(
          "overshoot_pct", [](const sim::ComparisonRow& r) { return r.metrics.overshoot_pct; }, "overshoot [%]")
      .def_property_readonly(
          "settling_time_s", [](const sim::ComparisonRow& r) { return r.metrics.settling_time; },
          "settling time [s]; NaN if never")
      .def_property_readonly(
          "max_abs_error_N", [](const sim::ComparisonRow& r) { return r.metrics.max_abs_error; }, "max |error| [N]")
      .def_property_readonly(
          "rms_error_N", [](const sim::ComparisonRow& r) { return r.metrics.rms_error; }, "RMS error [N]")
      .def("__repr__", [](const sim::ComparisonRow& r) {
        return fmt::format("ComparisonRow('{}', '{}', overshoot_pct={})", r.scenario, r.controller,
                           r.metrics.overshoot_pct);
      });
  m.def(
      "compare",
      [](const py::object& scenarios, bool allow_unstable) {
        // one scenario or a list of them, each controller checked, then run without the GIL
        std::vector<sim::Scenario> list;
        if (py::isinstance<sim::Scenario>(scenarios)) list.push_back(py::cast<sim::Scenario>(scenarios));
        else
          list = py::cast<std::vector<sim::Scenario>>(scenarios);
        return interruptible([&list, allow_unstable](SignalCheck&) {
          std::vector<sim::ComparisonRow> rows;
          for (const auto& s : list) {
            for (const auto& c : s.controllers) check_stable(s, c, allow_unstable);
            const auto part = sim::compare_scenario(s);
            rows.insert(rows.end(), part.begin(), part.end());
          }
          return rows;
        });
      },
      py::arg("scenarios"), py::arg("allow_unstable") = false,
      "Runs every controller of a Scenario (or of a list of them) and returns compare.csv's rows\n"
      "(list of ComparisonRow), as `grindforce compare`. The GIL is released; Ctrl-C raises\n"
      "KeyboardInterrupt within about 0.1 s.");
  m.def("comparison_csv", &sim::comparison_csv, py::arg("rows"), "compare.csv's text for `rows`.");
  m.def("comparison_markdown", &sim::comparison_markdown, py::arg("rows"), "compare.md's tables for `rows`.");
}

void bind_verdict(py::module_& m) {
  py::class_<sim::StabilityReport>(m, "Verdict",
                                   "What `grindforce stability` reports for one controller: the exact verdict, the\n"
                                   "paper's Routh approximation and the stiffness margin.")
      .def_readonly("controller", &sim::StabilityReport::controller, "controller name")
      .def_readonly("adaptation", &sim::StabilityReport::adaptation, "the adaptation form (DampingAdaptation)")
      .def_property_readonly(
          "exact", [](const sim::StabilityReport& r) { return r.adaptation == DampingAdaptation::product; },
          "the verdict is exact (product form) rather than a linearisation (literal_lambda)")
      .def_readonly("verdict", &sim::StabilityReport::verdict, "the exact discrete verdict (StabilityVerdict)")
      .def_property_readonly(
          "stable", [](const sim::StabilityReport& r) { return r.verdict.stable; }, "spectral radius < 1")
      .def_property_readonly(
          "spectral_radius", [](const sim::StabilityReport& r) { return r.verdict.spectral_radius; },
          "largest |eigenvalue| of the loop [-]")
      .def_property_readonly(
          "poles", [](py::object self) -> py::object { return self.attr("verdict").attr("poles"); },
          "every eigenvalue of the loop (complex128 array, z-plane)")
      .def_property_readonly(
          "margin", [](const sim::StabilityReport& r) { return stiffness_interval(r.margin); },
          "the stable stiffness interval (lo, hi) [N/m] found, or None")
      .def_readonly("routh", &sim::StabilityReport::routh, "the paper's Routh verdict (RouthVerdict)")
      .def_readonly("stiffness", &sim::StabilityReport::stiffness, "the nominal stiffness [N/m]")
      .def_property_readonly(
          "search_range", [](const sim::StabilityReport& r) { return std::make_pair(r.search_lo, r.search_hi); },
          "the stiffness range searched (lo, hi) [N/m]")
      .def_readonly("largest_stable_sigma", &sim::StabilityReport::largest_stable_sigma,
                    "for an unstable adaptive law: the largest stable sigma [-], or None")
      .def_readonly("smallest_stable_damping", &sim::StabilityReport::smallest_stable_damping,
                    "for an unstable loop: the smallest stable b [N*s/m], or None")
      .def("__repr__", [](const sim::StabilityReport& r) {
        return fmt::format("Verdict('{}', stable={}, spectral_radius={})", r.controller,
                           r.verdict.stable ? "True" : "False", r.verdict.spectral_radius);
      });
  m.def(
      "stability",
      [](sim::Scenario s, const py::object& controller, std::pair<double, double> range) {
        // the scenario is this call's copy (made with the GIL); the range as --stiffness-range takes it
        const ranges::Range k = ranges::kStiffness;
        const auto [lo, hi] = range;
        if (!(lo >= k.lo) || !(hi > lo) || !(hi <= k.hi))
          throw py::value_error(fmt::format(
              "stiffness_range ({}, {}): expected (LO, HI) in N/m with {:g} <= LO < HI <= {:g}", lo, hi, k.lo, k.hi));
        const sim::ControllerSpec spec = pick(s, controller);
        py::gil_scoped_release release;
        return sim::stability_report(s, spec, lo, hi);
      },
      py::arg("scenario"), py::arg("controller") = py::none(), py::arg("stiffness_range") = std::make_pair(10.0, 1e6),
      "The exact stability of one controller of `scenario` on its plant (a Verdict), as `grindforce\n"
      "stability`: controller None (the last), a name, a ControllerSpec or ImpedanceParams;\n"
      "stiffness_range (lo, hi) [N/m], the contact stiffness searched for the margin, 1 <= lo < hi <= 1e9.");
  m.def(
      "stability_text",
      [](const sim::Scenario& s, const std::vector<sim::StabilityReport>& reports) {
        return sim::stability_text(s, reports);
      },
      py::arg("scenario"), py::arg("verdicts"), "The command line's text block for each Verdict.");
  m.def("loop_plant", &sim::loop_plant, py::arg("scenario"),
        "The LoopPlant a scenario's plant and sensor make around a controller, at the nominal stiffness.");
  m.def(
      "stability_refusal",
      [](const sim::Scenario& s, const py::object& controller) { return sim::stability_refusal(s, pick(s, controller)); },
      py::arg("scenario"), py::arg("controller") = py::none(),
      "None when the loop is stable over the scenario's stiffness; else the message that refuses to run it.");
}

}  // namespace

void bind_simulation(py::module_& m) {
  bind_scenario(m);
  bind_trace(m);
  bind_compare(m);
  bind_verdict(m);
}

}  // namespace grindforce::python
