"""Python's scenarios, simulations, comparisons and stability verdicts against the command line's."""

import concurrent.futures
import csv
import json
import threading

import numpy as np
import pytest

import grindforce as g

COLUMNS = ["t", "f_desired", "f_reference", "f_measured", "f_contact", "x_reference", "x_command", "dx", "gamma"]


def read_trace_csv(path):
    """trace.csv's columns as float64 arrays; float() reads the shortest round-trip decimals exactly."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == COLUMNS
    data = np.array([[float(cell) for cell in row] for row in rows[1:]], dtype=np.float64)
    return {name: data[:, i] for i, name in enumerate(COLUMNS)}


def assert_bits_equal(a, b, name):
    """Equal bit for bit (so -0.0 differs from 0.0 and NaN equals the same NaN)."""
    assert a.shape == b.shape, name
    diff = np.flatnonzero(a.view(np.uint64) != b.view(np.uint64))
    assert diff.size == 0, f"{name}: {diff.size} samples differ, first at {diff[:1]}: {a[diff[:1]]} vs {b[diff[:1]]}"


@pytest.mark.parametrize(
    "scenario,controller,sets",
    [
        ("paper-6.1-flat", "dpavic", {}),
        ("paper-6.2-slope", "cic", {}),
        ("paper-6.1-flat", "dpavic", {"controllers.dpavic.sigma": 0.0045, "plant.environment.stiffness": 350.5}),
    ],
)
def test_trace_equals_the_command_lines_trace_csv_bit_for_bit(cli, tmp_path, scenario, controller, sets):
    args = [f"--set={k}={v!r}" for k, v in sets.items()]
    cli("simulate", scenario, "--controller", controller, "--out", tmp_path, *args)
    expected = read_trace_csv(tmp_path / "trace.csv")
    trace = g.simulate(g.load_scenario(scenario, sets), controller)
    for name in COLUMNS:
        assert_bits_equal(getattr(trace, name), expected[name], name)
    # and the text the module would write is the file's, byte for byte
    assert trace.to_csv() == (tmp_path / "trace.csv").read_text()


def test_metrics_equal_the_command_lines_metrics_json(cli, tmp_path):
    cli("simulate", "paper-6.1-flat", "--controller", "avic", "--out", tmp_path)
    expected = json.loads((tmp_path / "metrics.json").read_text())
    m = g.simulate(g.load_scenario("paper-6.1-flat"), "avic").metrics
    assert m.overshoot_pct == expected["overshoot_pct"]
    assert m.settling_time == expected["settling_time_s"]
    assert m.max_abs_error == expected["max_abs_error_N"]
    assert m.rms_error == expected["rms_error_N"]
    assert m.asdict()["overshoot_pct"] == m.overshoot_pct


def test_a_stiffness_disturbance_is_measured_apart_from_the_contact(cli, tmp_path):
    cli("simulate", "paper-5-stiffness", "--controller", "dpavic", "--out", tmp_path)
    expected = json.loads((tmp_path / "metrics.json").read_text())
    trace = g.simulate(g.load_scenario("paper-5-stiffness"), "dpavic")
    m = trace.metrics
    assert m.disturbance_start == 3.0
    assert m.overshoot_pct == expected["overshoot_pct"]
    assert m.disturbance_peak_pct == expected["disturbance_peak_pct"]
    # by hand from the trace: the contact's peak before 3 s, the disturbance's after
    before = trace.f_contact[trace.t < 3.0].max()
    after = trace.f_contact[trace.t >= 3.0].max()
    assert m.peak == before
    assert m.disturbance_peak_pct == pytest.approx(100.0 * (after - 5.0) / 5.0, rel=1e-12)
    # and measure_step takes the same onset
    again = g.measure_step(trace.t, trace.f_contact, 0.0, 10.0, 0.0, 5.0, disturbance_start=3.0)
    assert (again.overshoot_pct, again.disturbance_peak_pct) == (m.overshoot_pct, m.disturbance_peak_pct)


def test_compare_rows_equal_the_command_lines_compare_csv(cli, tmp_path):
    cli("compare", "paper-6.1-flat", "paper-2-ntd", "--out", tmp_path)
    rows = g.compare([g.load_scenario("paper-6.1-flat"), g.load_scenario("paper-2-ntd")])
    assert g.comparison_csv(rows) == (tmp_path / "compare.csv").read_text()
    first = rows[0]
    assert (first.scenario, first.controller) == ("paper-6.1-flat", "cic")
    assert first.paper_overshoot_pct == 34.31


def test_stability_equals_the_command_lines_json(cli):
    expected = json.loads(cli("stability", "paper-6.1-flat", "--json").stdout)
    scenario = g.load_scenario("paper-6.1-flat")
    for e in expected:
        v = g.stability(scenario, e["controller"])
        assert v.stable == e["stable"] and v.exact == e["exact"]
        assert v.spectral_radius == e["spectral_radius"]
        assert v.verdict.states == e["states"]
        assert list(v.margin) == e["stiffness_margin_N_per_m"]
        assert v.routh.stable == e["routh_stable"]
        assert v.stiffness == e["stiffness_N_per_m"]
        # the poles: as many as states, complex, the largest |z| the spectral radius
        assert v.poles.dtype == np.complex128 and v.poles.shape == (e["states"],)
        assert np.max(np.abs(v.poles)) == v.spectral_radius


def test_the_stiffness_margin_is_the_reports():
    scenario = g.load_scenario("paper-6.1-flat")
    c = scenario.controllers[-1]
    report = g.stability(scenario, c.name, stiffness_range=(10.0, 1e6))
    assert g.stiffness_margin(c.params, g.loop_plant(scenario), 10.0, 1e6) == report.margin
    assert report.margin[0] <= scenario.stiffness <= report.margin[1]


@pytest.mark.skipif(not g.has_mujoco, reason="built without MuJoCo")
def test_the_arm_equals_the_command_line(cli, tmp_path):
    sets = {"duration": 0.3, "metrics.steady_after": 0.1}
    cli("simulate", "panda-6.1-flat", "--out", tmp_path, *[f"--set={k}={v!r}" for k, v in sets.items()])
    trace = g.simulate(g.load_scenario("panda-6.1-flat", sets))
    expected = read_trace_csv(tmp_path / "trace.csv")
    for name in COLUMNS:
        assert_bits_equal(getattr(trace, name), expected[name], name)
    joints = np.loadtxt(tmp_path / "joints.csv", delimiter=",", skiprows=1)
    assert trace.arm_q.shape == (300, 7) and trace.arm_tool.shape == (300, 7)
    np.testing.assert_array_equal(trace.arm_q, joints[:, 1:8])


def test_the_tool_pad_plant_runs_as_itself_not_as_the_1d_plant(cli, tmp_path):
    """pad-6.1-flat names the tool-pad plant, runs as the command line runs it (bit for bit), and
    differs from the same file read as the 1-D plant (the plate alone)."""
    scenario = g.load_scenario("pad-6.1-flat")
    assert scenario.plant_model == "pad"
    cli("simulate", "pad-6.1-flat", "--out", tmp_path)
    trace = g.simulate(scenario)
    expected = read_trace_csv(tmp_path / "trace.csv")
    for name in COLUMNS:
        assert_bits_equal(getattr(trace, name), expected[name], name)
    assert trace.arm_q.shape == (0, 7)
    plate = g.simulate(g.load_scenario("pad-6.1-flat", {"plant.model": "1d"}), allow_unstable=True)
    assert g.load_scenario("pad-6.1-flat", {"plant.model": "1d"}).plant_model == "1d"
    assert np.max(np.abs(plate.x_command - trace.x_command)) > 1e-3


def test_columns_are_read_only_zero_copy_float64_of_the_runs_length():
    scenario = g.load_scenario("paper-6.1-flat")
    trace = g.simulate(scenario, "dpavic")
    assert len(trace) == scenario.samples == 10000
    for name in COLUMNS + ["delta_b"]:
        a = getattr(trace, name)
        assert a.dtype == np.float64 and a.shape == (scenario.samples,), name
        assert not a.flags.writeable and not a.flags.owndata, name
        # two reads view one buffer: the C++ vector, not a copy
        assert np.shares_memory(a, getattr(trace, name)), name
    assert list(trace.columns) == COLUMNS
    assert trace.arm_q.shape == (0, 7)
    np.testing.assert_allclose(trace.t[:3], [0.0, 0.001, 0.002])
    # a column keeps the run alive after the Trace is gone
    f = trace.f_contact
    del trace
    assert f.shape == (10000,) and np.isfinite(f).all()


def test_simulations_in_a_thread_pool_equal_serial_ones():
    scenarios = [g.load_scenario("paper-6.1-flat", {"controllers.dpavic.sigma": s}) for s in (0.002, 0.003, 0.004)]
    serial = [g.simulate(s, "dpavic").f_contact.copy() for s in scenarios]
    with concurrent.futures.ThreadPoolExecutor(max_workers=3) as pool:
        parallel = list(pool.map(lambda s: g.simulate(s, "dpavic").f_contact.copy(), scenarios))
    for a, b in zip(serial, parallel):
        assert_bits_equal(a, b, "f_contact")
    assert not np.array_equal(serial[0], serial[2])


def test_a_custom_controller_runs_as_custom():
    p = g.ImpedanceParams(law=g.ImpedanceLaw.cic, m=1.0, b=30.0, use_ntd=False)
    trace = g.simulate(g.load_scenario("paper-6.1-flat"), p)
    assert trace.controller == "custom" and trace.faults == 0
    assert trace.metrics.f_desired == 5.0


def test_a_simulation_reruns_into_its_trace_without_reallocating():
    scenario = g.load_scenario("paper-6.1-flat")
    simulation = g.Simulation(scenario, "dpavic")
    trace = simulation.run()
    view = trace.f_contact
    again = simulation.run(trace)
    assert again is trace and np.shares_memory(view, trace.f_contact)
    assert_bits_equal(trace.f_contact, g.simulate(scenario, "dpavic").f_contact, "f_contact")
    short = g.Simulation(g.load_scenario("paper-6.1-flat", {"duration": 1.0, "metrics.steady_after": 0.5}), "cic")
    with pytest.raises(ValueError, match="trace has 10000 samples, this scenario's run 1000"):
        short.run(trace)


def test_one_simulation_run_from_eight_threads_gives_each_trace_as_a_lone_run():
    # 8 threads x 3 runs of one Simulation corrupted 21-23 of 24 traces (no lock)
    scenario = g.load_scenario("paper-6.1-flat")
    simulation = g.Simulation(scenario, "dpavic")
    lone = simulation.run()
    expected = {name: getattr(lone, name).copy() for name in COLUMNS + ["delta_b"]}
    start = threading.Barrier(8)
    traces = []

    def runs():
        start.wait()
        traces.extend(simulation.run() for _ in range(3))

    threads = [threading.Thread(target=runs) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(traces) == 24
    for trace in traces:
        for name, column in expected.items():
            assert_bits_equal(getattr(trace, name), column, name)
        assert trace.metrics.overshoot_pct == lone.metrics.overshoot_pct and trace.faults == lone.faults


def test_one_controller_run_from_eight_threads_gives_each_series_as_a_whole_run():
    # the laws' run() released the GIL on the shared controller too; each call now runs on its own
    # copy and commits at its end, so every result is some whole run's: the j-th of a serial chain
    p = g.ImpedanceParams(law=g.ImpedanceLaw.dpavic, m=1.0, b=5.0, k=0.0, sigma=0.003)
    f_d = np.full(200_000, 10.0)
    f_m = np.random.default_rng(3).normal(4.0, 0.5, f_d.size)
    serial, serial_ntd = g.ImpedanceController(p), g.TrackingDifferentiator()
    chain = [serial.run(f_d, f_m, outputs=["dx"])["dx"].tobytes() for _ in range(24)]
    chain_ntd = [serial_ntd.run(f_d)[0].tobytes() for _ in range(24)]
    assert len(set(chain)) > 1
    shared, ntd = g.ImpedanceController(p), g.TrackingDifferentiator()
    start = threading.Barrier(8)
    results = []

    def runs():
        start.wait()
        for _ in range(3):
            results.append((shared.run(f_d, f_m, outputs=["dx"])["dx"].tobytes(), ntd.run(f_d)[0].tobytes()))

    threads = [threading.Thread(target=runs) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 24
    for dx, x1 in results:
        assert dx in chain and x1 in chain_ntd
    # the controller ends as one whole run left it, not a mixture of several
    ends = [np.frombuffer(dx)[-1] for dx in chain]
    assert shared.command_offset in ends and shared.state.samples % f_d.size == 0
