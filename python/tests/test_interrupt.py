"""Ctrl-C (SIGINT) stops a long call within a bound and leaves every object usable."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import grindforce as g

# how late a KeyboardInterrupt may come after SIGINT [s]: the module checks every 20 ms of work
BOUND = 0.2


@pytest.fixture(autouse=True)
def python_handles_sigint():
    """Python's own SIGINT handler, as an interactive Python has it: a process started in the
    background by a non-interactive shell (a CI script's `&`, nohup) inherits SIGINT ignored, and
    Python then installs no handler, so no KeyboardInterrupt could come whatever the module does."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def seconds_to_interrupt(call, delay=0.2):
    """Runs call() with SIGINT raised `delay` s in from a timer thread; returns the seconds from the
    signal to the KeyboardInterrupt. Fails if the call ran to its end (the signal was not heard)."""
    sent, finished = [], []

    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, fire)
    timer.start()
    try:
        try:
            call()
            finished.append(True)
        finally:
            # a signal after the call still lands here, inside the test
            timer.join()
            time.sleep(0.05)
    except KeyboardInterrupt:
        caught = time.monotonic()
    else:
        pytest.fail("SIGINT raised no KeyboardInterrupt")
    assert not finished, "the call ran to its end: SIGINT was not heard during it"
    return caught - sent[0]


def assert_bits_equal(a, b, name):
    """Equal bit for bit."""
    assert a.shape == b.shape, name
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name


def test_ctrl_c_stops_a_long_compare_of_1d_scenarios():
    # 40 scenarios of 100 s, 3 controllers each: about 3 s of runs
    scenario = g.load_scenario("paper-6.1-flat", {"duration": 100.0})
    assert seconds_to_interrupt(lambda: g.compare([scenario] * 40)) < BOUND
    # and the module runs on as before
    rows = g.compare(g.load_scenario("paper-6.1-flat"))
    assert [r.controller for r in rows] == ["cic", "avic", "dpavic"]


def test_ctrl_c_stops_a_long_controller_run_and_leaves_the_controller_unchanged():
    c = g.ImpedanceController(g.ImpedanceParams())
    c.run(np.full(10, 5.0), np.zeros(10))
    before = c.state
    f = np.zeros(20_000_000)  # about 1.4 s of step()
    assert seconds_to_interrupt(lambda: c.run(f, f, outputs=[])) < BOUND
    assert c.state.samples == before.samples == 10 and c.command_offset == before.dx
    ntd = g.TrackingDifferentiator()
    assert seconds_to_interrupt(lambda: ntd.run(f)) < BOUND
    assert ntd.reference == 0.0


@pytest.mark.skipif(not g.has_mujoco, reason="built without MuJoCo")
def test_ctrl_c_stops_a_long_arm_simulation_and_the_simulation_runs_again():
    # 600 s of the arm at 1 kHz: about 3 s, the signal 1 s in (past the set-up: the arm's model and
    # the trace's memory, which run to their end)
    scenario = g.load_scenario("panda-6.1-flat", {"duration": 600.0})
    assert seconds_to_interrupt(lambda: g.simulate(scenario, "dpavic"), delay=1.0) < BOUND
    simulation = g.Simulation(scenario, "dpavic")
    assert seconds_to_interrupt(simulation.run, delay=1.0) < BOUND
    # the stopped run let go of the simulation: the next call gets it at once (here to refuse a short trace)
    short = g.simulate(g.load_scenario("panda-6.1-flat", {"duration": 0.3, "metrics.steady_after": 0.1}))
    start = time.monotonic()
    with pytest.raises(ValueError, match="trace has 300 samples, this scenario's run 600000"):
        simulation.run(short)
    assert time.monotonic() - start < BOUND


@pytest.mark.skipif(not g.has_mujoco, reason="built without MuJoCo")
def test_ctrl_c_is_heard_while_waiting_for_another_threads_run():
    # another thread holds the Simulation for about 1 s; the main thread waits for it
    simulation = g.Simulation(g.load_scenario("panda-6.1-flat", {"duration": 200.0}), "dpavic")
    other = threading.Thread(target=simulation.run)
    other.start()
    time.sleep(0.1)
    try:
        assert seconds_to_interrupt(simulation.run) < BOUND
    finally:
        other.join()
