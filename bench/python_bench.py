#!/usr/bin/env python3
"""Benchmarks of the Python module (not a unit test): speed is measured here, never asserted.

1. A 10 s 1-D simulation (paper-6.1-flat, dpavic) from Python against the C++ benchmark
   BM_Simulate10s, which runs one Simulation into a reused trace: Simulation.run(trace) does the same
   work; simulate() also builds the Simulation, a new trace (fresh memory) and the Python objects,
   its per-call overhead.
2. ImpedanceController.run over 10^6 samples (all seven series, and dx alone) against a Python
   loop over step(), the same loop storing what run(outputs=["dx"]) returns, and the Python call
   alone (a step() refusing a NaN at its first check): the bound on any run()'s ratio.

    PYTHONPATH=build/ci/python python3 bench/python_bench.py [--bench build/ci/bin/grindforce_bench]

Prints medians and the machine's load average before and after.
"""

import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import grindforce as g


def median_time(fn, repetitions):
    """Median wall time of fn() over `repetitions` calls [s]."""
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def cpp_simulate_10s(bench, repetitions):
    """Median real time of BM_Simulate10s over repetitions [s]."""
    out = subprocess.run(
        [bench, "--benchmark_filter=^BM_Simulate10s$", f"--benchmark_repetitions={repetitions}",
         "--benchmark_min_time=0.02",
         "--benchmark_format=json"],
        capture_output=True, text=True, check=True).stdout
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    return statistics.median(b["real_time"] * scale[b["time_unit"]] for b in runs)


def main():
    parser = argparse.ArgumentParser(description="grindforce's Python benchmarks")
    parser.add_argument("--bench", default="build/ci/bin/grindforce_bench", help="the C++ benchmark program")
    parser.add_argument("--repetitions", type=int, default=11, help="repetitions of each measurement")
    args = parser.parse_args()
    load_before = os.getloadavg()

    # 1. the 10 s simulation, Python and C++, and the per-call overhead
    scenario = g.load_scenario("paper-6.1-flat")
    short = g.load_scenario("paper-6.1-flat", {"duration": 0.001, "metrics.steady_after": 0.0})
    assert len(g.simulate(scenario, "dpavic")) == 10000
    # as the C++ benchmark runs: one Simulation, its trace reused (no allocation, no fresh pages);
    # every Python figure measured in rounds interleaved with the C++ benchmark, since this VM's
    # speed drifts by up to 1.5x within seconds: the ratios are each round's, their median reported
    simulation = g.Simulation(scenario, "dpavic")
    trace = simulation.run()
    rounds = []
    for _ in range(2 * args.repetitions - 1):
        rounds.append({
            "reused": median_time(lambda: simulation.run(trace), 11),
            "new": median_time(lambda: g.simulate(scenario, "dpavic", allow_unstable=True), 11),
            "checked": median_time(lambda: g.simulate(scenario, "dpavic"), 11),
            "short": median_time(lambda: g.simulate(short, "dpavic", allow_unstable=True), 11),
            "cpp": cpp_simulate_10s(args.bench, 5),
        })

    def med(key):
        return statistics.median(r[key] for r in rounds)

    def ratio(key):
        return statistics.median(r[key] / r["cpp"] for r in rounds)

    cpp_10s, reused_10s, python_10s = med("cpp"), med("reused"), med("new")
    checked_10s, overhead = med("checked"), med("short")
    per_call = statistics.median(r["new"] - r["reused"] for r in rounds)

    # 2. the law over 10^6 samples: run() against a loop over step()
    n = 1_000_000
    f_d = np.where(np.arange(n) < n // 2, 5.0, 10.0)
    f_m = np.random.default_rng(1).normal(5.0, 0.1, n)
    params = scenario.controllers[-1].params
    controller = g.ImpedanceController(params)

    def vectorised():
        controller.reset()
        controller.run(f_d, f_m)

    def vectorised_dx():
        controller.reset()
        controller.run(f_d, f_m, outputs=["dx"])

    def loop():
        controller.reset()
        step = controller.step
        for fd, fm in zip(f_d.tolist(), f_m.tolist()):
            step(fd, fm)

    # the same loop collecting what run(outputs=["dx"]) returns: the offset and the status per sample
    def loop_collecting():
        controller.reset()
        step = controller.step
        dx = np.empty(n)
        status = np.empty(n, dtype=np.uint8)
        for k, (fd, fm) in enumerate(zip(f_d.tolist(), f_m.tolist())):
            status[k] = int(step(fd, fm))
            dx[k] = controller.command_offset

    # the floor of any loop over step(): a NaN desired force is refused at step()'s first check, so
    # this is the Python call and the loop alone (the state is left as it was)
    nan = float("nan")

    def loop_call_only():
        step = controller.step
        for fm in f_m.tolist():
            step(nan, fm)

    # interleaved too: each round times every variant once (run() as the median of 5)
    law_rounds = []
    for _ in range(3):
        law_rounds.append({
            "run": median_time(vectorised, 5),
            "run_dx": median_time(vectorised_dx, 5),
            "loop": median_time(loop, 1),
            "collecting": median_time(loop_collecting, 1),
            "call": median_time(loop_call_only, 1),
        })

    def law(key):
        return statistics.median(r[key] for r in law_rounds)

    def law_ratio(key, over):
        return statistics.median(r[key] / r[over] for r in law_rounds)

    run_1m, run_dx_1m, loop_1m, loop_collecting_1m, loop_call_1m = (
        law("run"), law("run_dx"), law("loop"), law("collecting"), law("call"))
    load_after = os.getloadavg()

    print(f"load average before {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}, "
          f"after {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f} ({os.cpu_count()} cores)")
    print(f"10 s 1-D simulation (paper-6.1-flat / dpavic, 10000 samples): {len(rounds)} rounds, each the median "
          "of 11 calls of each and of 5 repetitions of the C++ benchmark (20 ms each); medians over the rounds:")
    print(f"  C++ BM_Simulate10s (one Simulation, its trace reused)  {cpp_10s * 1e3:8.3f} ms")
    print(f"  Python Simulation.run(trace), the same work            {reused_10s * 1e3:8.3f} ms  "
          f"({ratio('reused'):.3f} x C++)")
    print(f"  Python simulate(allow_unstable=True): a new Simulation {python_10s * 1e3:8.3f} ms  "
          f"({ratio('new'):.3f} x C++)")
    print(f"    its per-call overhead over the reused run            {per_call * 1e3:8.3f} ms "
          "(a new trace's memory, first touched, and the objects)")
    print(f"    fixed cost of a call (a 1-sample run)                {overhead * 1e3:8.3f} ms")
    print(f"  Python simulate() with the stability check             {checked_10s * 1e3:8.3f} ms  "
          f"({ratio('checked'):.3f} x C++)")
    print("ImpedanceController over 10^6 samples (DPAVIC), medians of 3 interleaved rounds:")
    print(f"  run() (vectorised, all seven series)      {run_1m * 1e3:8.3f} ms")
    print(f"  run(outputs=['dx'])                       {run_dx_1m * 1e3:8.3f} ms")
    print(f"  Python loop over step()                   {loop_1m * 1e3:8.3f} ms  "
          f"({law_ratio('loop', 'run'):.1f} x run(), "
          f"{law_ratio('loop', 'run_dx'):.1f} x run(outputs=['dx']))")
    print(f"  the loop also storing dx and the status   {loop_collecting_1m * 1e3:8.3f} ms  "
          f"({law_ratio('collecting', 'run_dx'):.1f} x run(outputs=['dx']), which returns the same)")
    print(f"  the call alone (step refusing a NaN)      {loop_call_1m * 1e3:8.3f} ms  "
          f"(so no run() over a {run_dx_1m / n * 1e9:.0f} ns/sample step can be more than "
          f"{statistics.median((r['call'] + r['run_dx']) / r['run_dx'] for r in law_rounds):.0f} x a loop)")

if __name__ == "__main__":
    main()
