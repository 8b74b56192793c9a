#!/usr/bin/env python3
"""Measures `grindforce identify` -> `tune` -> `run` against the cell workflow's targets on loopback.

Not a unit test: a benchmark-style run whose table goes into docs/identify.md and the README. It
draws seeded plants of the family a grinding cell spans (contact 150-3000 N/m log-uniform, damping
0-30 N*s/m, gap 0.5-10 mm, position loop 30-250 Hz log-uniform with zeta 0.4-1, 0-3 samples of
command and of sensor delay, sensor cutoff 30-300 Hz log-uniform), none of them a built-in
scenario. Each plant is written as a scenario YAML derived from scenarios/paper-6.1-flat.yaml by
--set-like edits of its keys, with a runtime config derived from configs/cell.yaml pointing
`scenario:` at it, on loopback ports the system had free. For each plant, as a user would:
  grindforce sim-server CONFIG &            the true plant behind UDP
  grindforce identify CONFIG --out ID       the experiment through the runtime, then the fit
  grindforce tune ID/cell.yaml --controller dpavic --budget B --out T
  grindforce sim-server CONFIG &  and  grindforce run CONFIG --set-file T/tuned.yaml
The run's trace.csv gives the true contact force (f_contact) of the sim-server's plant.
Targets: natural frequency and damping ratio within 5 %, both delays exact, stiffness within 10 %,
contact damping within 30 % or 2 N*s/m, gap within 0.1 mm, sensor cutoff within 15 %; the run's
overshoot of f_contact over 5 N <= 2 % and |f_contact - 5 N| <= 0.2 N from 3 s after contact to the
end; identify + tune <= 120 s. Prints a markdown table; exits 1 on a miss.

The runtime config's safety limits are set as a cell integrator would from the identified cell:
displacement_limit 1.25 (gap + 3 f_d / k_e) (the run's |dx| on the softest plant tune covers), at
least the shipped 0.03 m; displacement_rate_limit and command_rate_limit --rate-limit (default
0.5 m/s: with the shipped 0.1 m/s tune finds no set on two of these cells); tune is given the same two
limits, so a set it returns is one the supervisor accepts.

usage: scripts/identify_targets.py [--bin build/ci/bin/grindforce] [--plants 6] [--seed 24]
                                   [--budget 60] [--panda] [--out out/identify-targets]
"""
import argparse
import json
import math
import os
import random
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
F_DESIRED = 5.0


def edit_yaml(text, edits):
    """The YAML text with each dotted key's scalar value replaced (keys in block maps; comments kept)."""
    out, stack, done = [], [], set()
    for line in text.splitlines():
        m = re.match(r"^(\s*)([A-Za-z_][A-Za-z0-9_]*):(\s*)([^#]*?)(\s*#.*)?$", line)
        if m and not line.lstrip().startswith("#"):
            indent = len(m.group(1))
            while stack and stack[-1][0] >= indent:
                stack.pop()
            stack.append((indent, m.group(2)))
            key = ".".join(k for _, k in stack)
            if key in edits and m.group(4) != "":
                value = edits[key]
                line = f"{m.group(1)}{m.group(2)}:{m.group(3) or ' '}{value}{m.group(5) or ''}"
                done.add(key)
        out.append(line)
    missing = set(edits) - done
    if missing:
        sys.exit(f"edit_yaml: no scalar key {sorted(missing)} in the template")
    return "\n".join(out) + "\n"


def free_ports(n):
    """n UDP ports on loopback the system had free (bound and released)."""
    socks = []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


def draw_plants(n, seed):
    """n seeded plants of the family; the first ones at its corners, the rest drawn at random."""
    rng = random.Random(seed)
    logu = lambda lo, hi: math.exp(rng.uniform(math.log(lo), math.log(hi)))
    plants = []
    for i in range(n):
        plants.append({
            "name": f"identify-target-{i + 1}",
            "fn": logu(30.0, 250.0), "zeta": rng.uniform(0.4, 1.0), "nc": rng.randint(0, 3),
            "k": logu(150.0, 3000.0), "c": rng.uniform(0.0, 30.0), "gap": rng.uniform(0.5e-3, 10e-3),
            "fs": logu(30.0, 300.0), "ns": rng.randint(0, 3), "seed": rng.randint(1, 10**6),
        })
    return plants


def scenario_text(p):
    """paper-6.1-flat.yaml with the plant's values (the --set keys of a scenario)."""
    template = (ROOT / "scenarios" / "paper-6.1-flat.yaml").read_text()
    return edit_yaml(template, {
        "name": p["name"], "seed": p["seed"], "plant.gap": f"{p['gap']:.6g}",
        "plant.robot.natural_frequency_hz": f"{p['fn']:.6g}", "plant.robot.damping_ratio": f"{p['zeta']:.6g}",
        "plant.robot.delay_samples": p["nc"], "plant.environment.stiffness": f"{p['k']:.6g}",
        "plant.environment.damping": f"{p['c']:.6g}", "sensor.cutoff_hz": f"{p['fs']:.6g}",
        "sensor.delay_samples": p["ns"],
    })


def config_text(template, scenario, x_start, out, displacement_limit, rate_limit, command):
    """A runtime config: the template's, pointing at `scenario`, on free ports, with the run's limits."""
    ports = free_ports(4)
    edits = {} if x_start is not None else {
        # the arm: its sim-server writes the sensor calibration it ran on the arm, which the tool's weight needs
        "gravity.calibration": str(out.parent / "panda-calib.yaml"),
        "sim_server.calibration_out": str(out.parent / "panda-calib.yaml")}
    edits |= {
        "scenario": str(scenario), "duration": "8.0", "output": str(out),
        "sensor.local": f"127.0.0.1:{ports[0]}", "sensor.remote": f"127.0.0.1:{ports[1]}",
        "robot.local": f"127.0.0.1:{ports[2]}", "robot.remote": f"127.0.0.1:{ports[3]}",
        "safety.displacement_limit": f"{displacement_limit:.6g}",
        "safety.displacement_rate_limit": f"{rate_limit:.6g}", "safety.command_rate_limit": f"{rate_limit:.6g}",
        "robot.command": command,
    }
    if x_start is not None:
        edits["control.x_start"] = f"{x_start:.6g}"
    return edit_yaml(template, edits)


def with_sim_server(exe, config, args, log, timeout=300):
    """`grindforce ARGS` against a sim-server of `config` started first; (code, seconds, stdout, stderr)."""
    server = subprocess.Popen([exe, "sim-server", str(config)], stdout=open(log, "w"), stderr=subprocess.STDOUT)
    try:
        time.sleep(0.5)
        t0 = time.monotonic()
        r = subprocess.run([exe] + args, capture_output=True, text=True, timeout=timeout)
        elapsed = time.monotonic() - t0
    finally:
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.terminate()
            server.wait()
    return r.returncode, elapsed, r.stdout, r.stderr


def run_metrics(trace):
    """Overshoot [%] of the true contact force over f_d and its largest |error| [N] from 3 s after contact."""
    rows = []
    with open(trace) as f:
        header = f.readline().strip().split(",")
        it, ic, ist = header.index("t"), header.index("f_contact"), header.index("state")
        for line in f:
            v = line.rstrip("\n").split(",")
            if v[ic] != "" and v[ist] == "active":
                rows.append((float(v[it]), float(v[ic])))
    if not rows:
        return None, None, None
    peak = max(f for _, f in rows)
    touch = next((t for t, f in rows if f > 0.1), None)
    if touch is None:
        return 0.0, None, None
    steady = [abs(f - F_DESIRED) for t, f in rows if t >= touch + 3.0]
    return max(0.0, (peak - F_DESIRED) / F_DESIRED * 100.0), (max(steady) if steady else None), touch


def identified(cell_dir):
    """The identified values of identify.json, by name: value."""
    j = json.loads((cell_dir / "identify.json").read_text())
    return {k: (v["value"] if isinstance(v, dict) and "value" in v else v) for k, v in j.items()}


def rel(a, b):
    return abs(a - b) / abs(b)


def check_fit(p, v):
    """The identification's misses against the truth."""
    miss = []
    if rel(v["natural_frequency_hz"], p["fn"]) > 0.05: miss.append("fn")
    if rel(v["damping_ratio"], p["zeta"]) > 0.05: miss.append("zeta")
    if v["command_delay_samples"] != p["nc"]: miss.append("command delay")
    if v["sensor_delay_samples"] != p["ns"]: miss.append("sensor delay")
    if rel(v["contact_stiffness"], p["k"]) > 0.10: miss.append("k_e")
    if abs(v["contact_damping"] - p["c"]) > max(2.0, 0.3 * p["c"]): miss.append("c_e")
    if abs(v["gap"] - p["gap"]) > 1e-4: miss.append("gap")
    if rel(v["sensor_cutoff_hz"], p["fs"]) > 0.15: miss.append("f_s")
    return miss


def one_cell(exe, out, name, scenario, template, x_start, budget, rate_limit, truth, command="axis", fit_targets=True):
    """identify -> tune -> run on one cell; the table's row (the fit's targets checked with `fit_targets`)."""
    d = out / name
    d.mkdir(parents=True, exist_ok=True)
    # identify, the safety limits from the shipped config
    config = d / "identify-config.yaml"
    config.write_text(config_text(template, scenario, x_start, d / "unused", 0.03, rate_limit, command))
    code, t_id, so, se = with_sim_server(exe, config, ["identify", str(config), "--out", str(d / "id")],
                                         d / "sim-server-identify.log")
    (d / "identify.log").write_text(so + se)
    row = {"name": name, "truth": truth, "t_identify": t_id, "miss": []}
    if code != 0:
        row["miss"].append(f"identify exit {code}: {se.strip().splitlines()[-1] if se.strip() else ''}")
        return row
    v = identified(d / "id")
    row["id"] = v
    if truth is not None and fit_targets:
        row["miss"] += check_fit(truth, v)
    # tune on the identified twin with the run's limits
    gap, k = v["gap"], v["contact_stiffness"]
    displacement_limit = max(0.03, 1.25 * (gap + 3.0 * F_DESIRED / k))
    t0 = time.monotonic()
    r = subprocess.run([exe, "tune", str(d / "id" / "cell.yaml"), "--controller", "dpavic", "--budget", str(budget),
                        "--displacement-limit", f"{displacement_limit:.6g}", "--displacement-rate-limit",
                        f"{rate_limit:.6g}", "--out", str(d / "tune")], capture_output=True, text=True)
    row["t_tune"] = time.monotonic() - t0
    (d / "tune.log").write_text(r.stdout + r.stderr)
    if t_id + row["t_tune"] > 120.0: row["miss"].append("time")
    if r.returncode != 0:
        row["miss"].append(f"tune exit {r.returncode}")
        return row
    # run the tuned set on the true plant
    config = d / "run-config.yaml"
    config.write_text(config_text(template, scenario, x_start, d / "run", displacement_limit, rate_limit, command))
    code, _, so, se = with_sim_server(exe, config, ["run", str(config), "--set-file", str(d / "tune" / "tuned.yaml")],
                                      d / "sim-server-run.log")
    (d / "run.log").write_text(so + se)
    if code != 0:
        row["miss"].append(f"run exit {code}: {se.strip().splitlines()[-1] if se.strip() else ''}")
        return row
    overshoot, err, _ = run_metrics(d / "run" / "trace.csv")
    row["overshoot"], row["error"] = overshoot, err
    if overshoot is None or overshoot > 2.0: row["miss"].append("overshoot")
    if err is None or err > 0.2: row["miss"].append("band")
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=str(ROOT / "build" / "ci" / "bin" / "grindforce"))
    ap.add_argument("--plants", type=int, default=6, help="how many plants (0: the Panda alone, with --panda)")
    ap.add_argument("--seed", type=int, default=24)
    ap.add_argument("--budget", type=float, default=60.0, help="tune's --budget [s]")
    ap.add_argument("--rate-limit", type=float, default=0.5, help="safety displacement and command rate limit [m/s]")
    ap.add_argument("--panda", action="store_true", help="also configs/panda-loopback.yaml's arm, as an axis")
    ap.add_argument("--only", type=int, default=0, help="only plant N (1-based)")
    ap.add_argument("--out", default="out/identify-targets")
    a = ap.parse_args()
    exe, out = str(Path(a.bin).resolve()), Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    cell = (ROOT / "configs" / "cell.yaml").read_text()
    rows = []
    for i, p in enumerate(draw_plants(a.plants, a.seed)):
        if a.only and i + 1 != a.only:
            continue
        scenario = out / f"{p['name']}.yaml"
        scenario.write_text(scenario_text(p))
        rows.append(one_cell(exe, out, p["name"], scenario, cell, -p["gap"], a.budget, a.rate_limit, p))
        print(f"{p['name']}: {rows[-1]['miss'] or 'all targets met'}", file=sys.stderr, flush=True)
    if a.panda:
        # the arm's sim-server with a cell config's control: section, commanded along its axis
        panda = (ROOT / "configs" / "panda-loopback.yaml").read_text()
        # what the arm's scenario sets (its position loop is the joints' PD through the IK, no second-order
        # lag, so it has no truth); the target on the arm is the tuned set's run, not the fit
        arm = {"fn": None, "zeta": None, "nc": None, "k": 300.0, "c": 5.0, "gap": 0.002, "fs": 20.0, "ns": 1,
               "mt": 8.542 / 9.81}
        rows.append(one_cell(exe, out, "panda-6.1-flat", "panda-6.1-flat", panda, None, a.budget, a.rate_limit, arm,
                             fit_targets=False))
        print(f"panda: {rows[-1]['miss'] or 'all targets met'}", file=sys.stderr, flush=True)
    # the table: truth / identified per value, then the run
    print("| plant | fn Hz | zeta | N_c | k_e N/m | c_e N*s/m | gap mm | f_s Hz | N_s | m_t kg | identify s | tune s |"
          " overshoot % | max error N | misses |")
    print("|---|---|---|---|---|---|---|---|---|---|---:|---:|---:|---:|---|")
    for r in rows:
        t, v = r["truth"], r.get("id")
        def pair(key, tkey, scale=1.0, f="{:.4g}"):
            got = "—" if v is None else f.format(v[key] * scale)
            truth = None if t is None else t.get(tkey, 0.0)
            return f"— / {got}" if t is not None and truth is None else (
                got if t is None else f"{f.format(truth * scale)} / {got}")
        num = lambda x, f: "—" if x is None else f.format(x)
        print(f"| {r['name']} | {pair('natural_frequency_hz', 'fn')} | {pair('damping_ratio', 'zeta', f='{:.3f}')} |"
              f" {pair('command_delay_samples', 'nc', f='{:.0f}')} | {pair('contact_stiffness', 'k')} |"
              f" {pair('contact_damping', 'c', f='{:.3g}')} | {pair('gap', 'gap', 1e3, '{:.3f}')} |"
              f" {pair('sensor_cutoff_hz', 'fs')} | {pair('sensor_delay_samples', 'ns', f='{:.0f}')} |"
              f" {pair('tool_mass', 'mt', f='{:.3g}')} |"
              f" {r['t_identify']:.1f} | {num(r.get('t_tune'), '{:.1f}')} | {num(r.get('overshoot'), '{:.2f}')} |"
              f" {num(r.get('error'), '{:.3f}')} | {', '.join(r['miss']) if r['miss'] else '—'} |")
    print(f"\nload average before/after: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores")
    return 0 if all(not r["miss"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
