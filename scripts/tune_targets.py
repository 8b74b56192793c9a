#!/usr/bin/env python3
"""Measures `grindforce tune` against tune's targets on the built-in scenarios.

Not a unit test: a benchmark-style run whose table goes into the README. For each scenario it tunes
DPAVIC, then checks the result independently of the tuner, with the command line a user has:
  simulate --set-file tuned.yaml   -> overshoot, settling, steady max |error| (metrics.json)
  simulate (the scenario's own set) -> the settling time to beat
  stability --set-file tuned.yaml --stiffness-range 1:1e9 -> stable, and its margin covers k/3..3k
Targets: 1-D overshoot <= 1 % (the contact's: a stiffness disturbance's peak is reported apart and
bounded by the steady error), arm <= 2 %; steady max |error| <= 0.2 N; settling no slower than the
scenario's parameters (1-D); stable at k/3 and 3k; tuned in <= 30 s (1-D) and <= 10 min (arm).

usage: scripts/tune_targets.py [--bin build/release/bin/grindforce] [--arm] [--out out/tune-targets]
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ONE_D = ["paper-5-curved", "paper-5-stiffness", "paper-6.1-flat", "paper-6.2-slope", "paper-6.3-curvature",
         "paper-6.4-grinding"]
ARM = ["panda-5-curved", "panda-5-stiffness", "panda-5-patch", "panda-6.1-flat", "panda-6.2-slope",
       "panda-6.3-curvature", "panda-6.4-grinding"]


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode not in (0, 2):
        sys.exit(f"failed: {' '.join(args)}\n{r.stderr}")
    return r


def metrics(exe, scenario, controller, out, extra):
    run([exe, "simulate", scenario, "--controller", controller, "--out", str(out), "--allow-unstable"] + extra)
    return json.loads((out / "metrics.json").read_text())


def stiffness(exe, scenario):
    r = run([exe, "stability", scenario, "--controller", "dpavic", "--json"])
    return json.loads(r.stdout)[0]["stiffness_N_per_m"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="build/release/bin/grindforce")
    ap.add_argument("--arm", action="store_true", help="also the panda-* scenarios (about 3 min each)")
    ap.add_argument("--out", default="out/tune-targets")
    a = ap.parse_args()
    exe, out = a.bin, Path(a.out)
    rows, ok_all = [], True
    for scenario in ONE_D + (ARM if a.arm else []):
        arm = scenario.startswith("panda")
        controller = "dpavic_tuned" if arm else "dpavic"
        d = out / scenario
        # the search
        t0 = time.monotonic()
        run([exe, "tune", scenario, "--controller", controller, "--out", str(d / "tune")])
        elapsed = time.monotonic() - t0
        tuned = ["--set-file", str(d / "tune" / "tuned.yaml")]
        # the check, by the commands a user has
        m = metrics(exe, scenario, controller, d / "tuned", tuned)
        base = metrics(exe, scenario, controller, d / "scenario", [])
        k = stiffness(exe, scenario)
        verdict = json.loads(run([exe, "stability", scenario, "--controller", controller, "--json",
                                  "--stiffness-range", "1:1e9"] + tuned).stdout)[0]
        margin = verdict["stiffness_margin_N_per_m"]
        stable = verdict["stable"] and margin is not None and margin[0] <= k / 3.0 and margin[1] >= 3.0 * k
        settle, settle0 = m["settling_time_s"], base["settling_time_s"]
        checks = {
            "overshoot": m["overshoot_pct"] <= (2.0 if arm else 1.0),
            "band": m["max_abs_error_N"] is not None and m["max_abs_error_N"] <= 0.2,
            "settling": arm or (settle is not None and (settle0 is None or settle <= settle0)),
            "stable x3": stable,
            "time": elapsed <= (600.0 if arm else 30.0),
        }
        ok_all &= all(checks.values())
        rows.append((scenario, base["overshoot_pct"], m["overshoot_pct"], m.get("disturbance_peak_pct"), settle0,
                     settle, m["max_abs_error_N"], stable, elapsed, [n for n, v in checks.items() if not v]))
    # the table
    # (the overshoot is the contact's; a stiffness disturbance's own peak is its own column, and the
    # steady max error covers it)
    print("| scenario | scenario's overshoot % | tuned overshoot % | tuned disturbance peak % | scenario's settling s |"
          " tuned settling s | tuned steady max error N | stable k/3..3k | tune time s | misses |")
    print("|---|---:|---:|---:|---:|---:|---:|---|---:|---|")
    fmt = lambda v: "never" if v is None else f"{v:.3f}"
    for s, o0, o, dp, t0, t, e, st, el, miss in rows:
        peak = "—" if dp is None else f"{dp:.2f}"
        print(f"| {s} | {o0:.2f} | {o:.2f} | {peak} | {fmt(t0)} | {fmt(t)} | {e:.3f} | {'yes' if st else 'no'} |"
              f" {el:.1f} | {', '.join(miss) if miss else '—'} |")
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(main())
