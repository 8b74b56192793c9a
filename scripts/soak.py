#!/usr/bin/env python3
"""Soak test: `run` against `sim-server` through `fault-proxy` at 1 kHz for a long time (not in CI).

Builds nothing: it takes the grindforce binary. For the whole --duration it runs segments of
--segment seconds, each a fresh sim-server, fault-proxy and `run` on free loopback ports
(paper-6.1-flat / DPAVIC, the shipped real-time settings), the proxy injecting realistic faults
on all four directions (default: 0.5 % loss, 0.1 % duplicates, 0.1 % reorders, 1 % of datagrams
2 ms late), with `stress-ng --cpu 1` beside them. A segment that ends in a fault is counted and the
next starts, as an operator would restart. It reports:

- cycles, and whether every cycle is in each trace (contiguous cycle numbers, as many as stats.json says);
- the faults and their causes, each classified: injected (a burst of the proxy's drops just before
  it), a VM stall (the loop's own period, or the sim-server's stream as the proxy saw it, or the
  proxy's own loop, shows a gap of >= --stall-ms around it, with no injected burst), or unexplained;
- every stall of each kind, faulted or not;
- the runtime's lost / late / malformed counts beside what the proxy injected;
- the force error over the whole time after each segment's settling (max |f - f_d| and RMS);
- the resident memory of `run` (VmRSS) at the start and the end of each segment;
- the period's p99 and p99.9 over all cycles (from the traces' period column).

Usage: python3 scripts/soak.py --exe build/ci/bin/grindforce --duration 600 --out out/soak
"""

import argparse
import csv
import json
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time


def free_ports(n):
    """n distinct free UDP ports on loopback (bound, then released)."""
    socks, ports = [], []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
        ports.append(s.getsockname()[1])
    for s in socks:
        s.close()
    return ports


def supervisor_drain_cycles():
    """The supervisor's kDeadlineMissDrainCycles, read from its header: on-time cycles that drain one
    missed deadline from its leaky count (the overload rule recomputes that count)."""
    header = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "include", "grindforce", "core",
                          "safety_supervisor.hpp")
    with open(header, encoding="utf-8") as f:
        m = re.search(r"kDeadlineMissDrainCycles = (\d+);", f.read())
    if m is None:
        sys.exit(f"soak.py: no kDeadlineMissDrainCycles in {header}")
    return int(m.group(1))


DEADLINE_MISS_DRAIN_CYCLES = supervisor_drain_cycles()


def runtime_yaml(args, out_dir, sensor_local, sensor_remote, robot_local, robot_remote, duration):
    """The runtime config `run` or `sim-server` reads (every other key at its default)."""
    return f"""scenario: {args.scenario}
controller: {args.controller}
duration: {duration}
output: {out_dir}
startup_timeout: 10.0
sensor:
  local: 127.0.0.1:{sensor_local}
  remote: 127.0.0.1:{sensor_remote}
robot:
  local: 127.0.0.1:{robot_local}
  remote: 127.0.0.1:{robot_remote}
realtime:
  enabled: true
  priority: 80
  spin_us: 250
  cpu: 1
  writer_cpu: 0
safety:
  deadline_miss_budget: {args.deadline_miss_budget}
sim_server:
  idle_timeout: 1.0
  max_duration: {duration + 60}
"""


def proxy_yaml(args, seed, p, duration):
    """The fault proxy's config: the four endpoints of each link, the faults on every direction."""
    return f"""seed: {seed}
duration: {duration + 60}
priority: 80
silence_ms: {args.stall_ms}
stall_ms: {args.stall_ms}
faults:
  loss: {args.loss}
  duplicate: {args.duplicate}
  reorder: {args.reorder}
  delay: {args.delay}
  delay_ms: {args.delay_ms}
  jitter_ms: {args.jitter_ms}
sensor:
  controller: 127.0.0.1:{p['run_sensor']}
  controller_side: 127.0.0.1:{p['proxy_sensor_c']}
  hardware_side: 127.0.0.1:{p['proxy_sensor_h']}
  hardware: 127.0.0.1:{p['sim_sensor']}
robot:
  controller: 127.0.0.1:{p['run_robot']}
  controller_side: 127.0.0.1:{p['proxy_robot_c']}
  hardware_side: 127.0.0.1:{p['proxy_robot_h']}
  hardware: 127.0.0.1:{p['sim_robot']}
"""


def vm_rss_kb(pid):
    """VmRSS of a process [kB], or None when it is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def read_trace(path):
    """The trace's cycles, t, f_desired, f_measured, period_ns and state columns."""
    rows = {"cycle": [], "t": [], "f_desired": [], "f_measured": [], "period_ns": [], "state": []}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows["cycle"].append(int(r["cycle"]))
            rows["t"].append(float(r["t"]))
            rows["f_desired"].append(float(r["f_desired"]))
            rows["f_measured"].append(float(r["f_measured"]) if r["f_measured"] not in ("", "nan") else math.nan)
            rows["period_ns"].append(float(r["period_ns"]) if r["period_ns"] else 0.0)
            rows["state"].append(r["state"])
    return rows


def read_events(path):
    """The proxy's events: (time_ns, direction, kind, value)."""
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out.append((int(r["time_ns"]), r["direction"], r["kind"], int(r["value"])))
    return out


def percentile(sorted_values, q):
    """The q-quantile (nearest rank) of sorted values."""
    if not sorted_values:
        return math.nan
    k = min(len(sorted_values) - 1, max(0, math.ceil(q * len(sorted_values)) - 1))
    return sorted_values[k]


def stop(proc, sig=signal.SIGINT, wait=10.0):
    """Stops a child we started: the signal, then SIGKILL when it does not end in time."""
    if proc.poll() is not None:
        return proc.returncode
    proc.send_signal(sig)
    try:
        return proc.wait(timeout=wait)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


def run_segment(args, index, seg_dir, duration):
    """One segment: sim-server, fault-proxy and run; returns what it measured."""
    names = ["run_sensor", "run_robot", "proxy_sensor_c", "proxy_robot_c", "proxy_sensor_h", "proxy_robot_h",
             "sim_sensor", "sim_robot"]
    p = dict(zip(names, free_ports(len(names))))
    os.makedirs(seg_dir, exist_ok=True)
    run_cfg = os.path.join(seg_dir, "run.yaml")
    sim_cfg = os.path.join(seg_dir, "sim.yaml")
    proxy_cfg = os.path.join(seg_dir, "proxy.yaml")
    out_dir = os.path.join(seg_dir, "out")
    with open(run_cfg, "w") as f:
        f.write(runtime_yaml(args, out_dir, p["run_sensor"], p["proxy_sensor_c"], p["run_robot"], p["proxy_robot_c"],
                             duration))
    with open(sim_cfg, "w") as f:
        f.write(runtime_yaml(args, out_dir + "-sim", p["proxy_sensor_h"], p["sim_sensor"], p["proxy_robot_h"],
                             p["sim_robot"], duration))
    with open(proxy_cfg, "w") as f:
        f.write(proxy_yaml(args, args.seed + index, p, duration))
    logs = {k: open(os.path.join(seg_dir, k + ".log"), "w") for k in ("sim", "proxy", "run")}
    report = os.path.join(seg_dir, "proxy.json")
    events = os.path.join(seg_dir, "events.csv")
    sim = subprocess.Popen([args.exe, "sim-server", sim_cfg], stdout=logs["sim"], stderr=subprocess.STDOUT)
    proxy = subprocess.Popen([args.exe, "fault-proxy", proxy_cfg, "--report", report, "--events", events],
                             stdout=logs["proxy"], stderr=subprocess.STDOUT)
    time.sleep(0.3)
    run = subprocess.Popen([args.exe, "run", run_cfg], stdout=logs["run"], stderr=subprocess.STDOUT)
    # VmRSS once a second: the first after a second of running, and the last
    rss = []
    start = time.monotonic()
    while run.poll() is None:
        time.sleep(0.5)
        if time.monotonic() - start >= 1.0:
            kb = vm_rss_kb(run.pid)
            if kb is not None:
                rss.append(kb)
    run_rc = run.returncode
    stop(proxy)
    try:
        sim.wait(timeout=10)
    except subprocess.TimeoutExpired:
        stop(sim)
    for f in logs.values():
        f.close()
    seg = {"index": index, "dir": seg_dir, "run_rc": run_rc, "rss_start_kb": rss[0] if rss else None,
           "rss_end_kb": rss[-1] if rss else None}
    stats_path = os.path.join(out_dir, "stats.json")
    seg["stats"] = json.load(open(stats_path)) if os.path.exists(stats_path) else None
    seg["proxy"] = json.load(open(report)) if os.path.exists(report) else None
    seg["trace"] = read_trace(os.path.join(out_dir, "trace.csv")) if os.path.exists(
        os.path.join(out_dir, "trace.csv")) else None
    seg["events"] = read_events(events) if os.path.exists(events) else []
    return seg


def classify(seg, args):
    """Every stall of the segment, and its fault's explanation (injected, overload, vm_stall, unexplained)."""
    trace, events, stats = seg["trace"], seg["events"], seg["stats"]
    stall_ns = args.stall_ms * 1e6
    # the trace's cycles on the proxy's clock: the run's first command is the robot link's first
    # datagram to the hardware; cycle k starts the sum of the periods after it
    anchor = next((t for t, d, k, _ in events if k == "first_datagram" and d == "robot.to_hardware"), None)
    cycle_ns = []
    acc = 0.0
    for period in (trace["period_ns"] if trace else []):
        acc += period
        cycle_ns.append(acc)
    loop_stalls = [(i, trace["period_ns"][i]) for i in range(len(cycle_ns)) if trace["period_ns"][i] >= stall_ns]
    server_stalls = [(t, v) for t, d, k, v in events if k == "silence" and d == "sensor.to_controller"]
    proxy_stalls = [(t, v) for t, d, k, v in events if k == "stall"]
    result = {"loop_stalls": len(loop_stalls), "server_stalls": len(server_stalls), "proxy_stalls": len(proxy_stalls),
              "loop_stall_ms": [round(v / 1e6, 1) for _, v in loop_stalls],
              "server_stall_ms": [round(v / 1e6, 1) for _, v in server_stalls],
              "proxy_stall_ms": [round(v / 1e6, 1) for _, v in proxy_stalls],
              "fault": stats["fault"] if stats else "no stats", "explanation": None}
    if not stats or stats["fault"] == "none":
        return result
    # the fault's time on the proxy's clock, and what lies in the window before it
    k = stats["fault_cycle"]
    window = args.window_ms * 1e6
    t_fault = anchor + cycle_ns[min(k, len(cycle_ns) - 1)] if anchor is not None and cycle_ns else None
    loop_near = any(k - args.window_ms <= i <= k + 2 for i, _ in loop_stalls)
    # a silence or stall is logged at its end and lasted its value: it explains the fault when it
    # overlaps the window before it
    def near(end, length):
        return t_fault is not None and end - length <= t_fault + 5e6 and end >= t_fault - window

    server_near = any(near(t, v) for t, v in server_stalls)
    proxy_near = any(near(t, v) for t, v in proxy_stalls)
    # injected: enough of the proxy's gaps on the faulted link's records just before it (at 0.5 % loss,
    # 10 in 50 ms do not happen by chance)
    direction = {"sensor_timeout": "sensor.to_controller", "sequence_gap": "sensor.to_controller",
                 "robot_timeout": "robot.to_controller"}.get(stats["fault"])
    gaps = ("lost", "burst", "truncated", "corrupted", "delayed", "reordered")
    drops = [t for t, d, kind, _ in events if kind in gaps and (direction is None or d == direction) and
             t_fault is not None and t_fault - args.drop_window_ms * 1e6 <= t <= t_fault + 5e6]
    # overload: a deadline_overrun whose budget the trace's own periods spend (each period of n
    # sample times missed n - 1 deadlines; the supervisor's leaky count, a tenth drained per cycle
    # on time, recomputed from them up to the fault)
    overload = None
    if stats["fault"] == "deadline_overrun" and trace and trace["period_ns"]:
        period_ns = 1e9 * (trace["t"][1] - trace["t"][0]) if len(trace["t"]) > 1 else 1e6
        level, missed_total = 0, 0
        for p in trace["period_ns"][1:min(k, len(trace["period_ns"])) + 1]:
            missed = max(0, int(round(p / period_ns)) - 1)
            missed_total += missed
            level = level + DEADLINE_MISS_DRAIN_CYCLES * missed if missed > 0 else max(0, level - 1)
        if level > DEADLINE_MISS_DRAIN_CYCLES * args.deadline_miss_budget:
            overload = missed_total
    if len(drops) >= args.burst_drops:
        where = direction or "any link"
        result["explanation"] = f"injected ({len(drops)} gaps on {where} within {args.drop_window_ms} ms)"
    elif overload is not None:
        result["explanation"] = f"overload (the loop's own periods missed {overload} deadlines before it)"
    elif loop_near or server_near or proxy_near:
        what = [n for n, b in (("loop", loop_near), ("sim-server", server_near), ("proxy", proxy_near)) if b]
        result["explanation"] = "vm_stall (" + ", ".join(what) + ")"
    else:
        result["explanation"] = "unexplained"
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", required=True, help="the grindforce binary")
    ap.add_argument("--duration", type=float, default=3600.0, help="total time [s] (default 3600)")
    ap.add_argument("--segment", type=float, default=60.0, help="length of each run [s] (default 60)")
    ap.add_argument("--out", default="out/soak", help="working directory (replaced)")
    ap.add_argument("--scenario", default="paper-6.1-flat")
    ap.add_argument("--controller", default="dpavic")
    ap.add_argument("--seed", type=int, default=1, help="the proxy's seed of the first segment (then +1 each)")
    ap.add_argument("--loss", type=float, default=0.005)
    ap.add_argument("--duplicate", type=float, default=0.001)
    ap.add_argument("--reorder", type=float, default=0.001)
    ap.add_argument("--delay", type=float, default=0.01, help="share of datagrams delayed")
    ap.add_argument("--delay-ms", type=float, default=2.0)
    ap.add_argument("--jitter-ms", type=float, default=0.0)
    ap.add_argument("--settle", type=float, default=1.0, help="force error counted after this long in a segment [s]")
    ap.add_argument("--stall-ms", type=float, default=10.0, help="a gap this long is a stall [ms]")
    ap.add_argument("--window-ms", type=float, default=150.0, help="what lies this long before a fault explains it")
    ap.add_argument("--burst-drops", type=int, default=10, help="injected gaps that explain a fault")
    ap.add_argument("--drop-window-ms", type=float, default=50.0, help="... when within this long before it")
    ap.add_argument("--no-stress", action="store_true", help="no stress-ng neighbour")
    ap.add_argument("--deadline-miss-budget", type=int, default=50,
                    help="the runs' safety.deadline_miss_budget, and the overload rule's (default 50)")
    args = ap.parse_args()
    if not os.access(args.exe, os.X_OK):
        sys.exit(f"soak: --exe {args.exe}: not an executable")
    if args.segment <= 1.0 or args.duration < args.segment:
        sys.exit(f"soak: --segment {args.segment} must be > 1 s and at most --duration {args.duration}")
    shutil.rmtree(args.out, ignore_errors=True)
    os.makedirs(args.out)
    stress = None
    if not args.no_stress:
        if shutil.which("stress-ng") is None:
            sys.exit("soak: stress-ng is not installed (scripts/install-deps.sh installs it; or --no-stress)")
        stress = subprocess.Popen(["stress-ng", "--cpu", "1", "--timeout", f"{int(args.duration + 600)}s"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    segments = []
    t0 = time.monotonic()
    try:
        index = 0
        while time.monotonic() - t0 < args.duration - 1.0:
            length = min(args.segment, args.duration - (time.monotonic() - t0))
            if length < 2.0:
                break
            seg = run_segment(args, index, os.path.join(args.out, f"seg{index:03d}"), round(length, 3))
            seg["classified"] = classify(seg, args)
            s = seg["stats"]
            print(f"segment {index}: {s['cycles'] if s else '?'} cycles, fault {seg['classified']['fault']}"
                  f"{' (' + seg['classified']['explanation'] + ')' if seg['classified']['explanation'] else ''}, "
                  f"RSS {seg['rss_start_kb']} -> {seg['rss_end_kb']} kB, stalls loop/server/proxy "
                  f"{seg['classified']['loop_stalls']}/{seg['classified']['server_stalls']}/"
                  f"{seg['classified']['proxy_stalls']}", flush=True)
            segments.append(seg)
            index += 1
    finally:
        if stress is not None:
            stop(stress, signal.SIGTERM)
    report(args, segments, time.monotonic() - t0)


def report(args, segments, elapsed):
    """The soak's figures over all segments, printed and written to OUT/soak.json."""
    cycles = 0
    contiguous = True
    periods = []
    max_err, sum_sq, n_err = 0.0, 0.0, 0
    faults = {}
    explained = {}
    runtime_counts = {"sensor": {"lost": 0, "late": 0, "malformed": 0}, "robot": {"lost": 0, "late": 0, "malformed": 0}}
    injected = {}
    rss_growth = []
    stalls = {"loop": 0, "server": 0, "proxy": 0}
    for seg in segments:
        s, tr, c = seg["stats"], seg["trace"], seg["classified"]
        stalls["loop"] += c["loop_stalls"]
        stalls["server"] += c["server_stalls"]
        stalls["proxy"] += c["proxy_stalls"]
        if s is None or tr is None:
            contiguous = False
            faults["no stats (run failed)"] = faults.get("no stats (run failed)", 0) + 1
            continue
        cycles += s["cycles"]
        if tr["cycle"] != list(range(len(tr["cycle"]))) or len(tr["cycle"]) != s["cycles"]:
            contiguous = False
        periods.extend(p for p in tr["period_ns"][1:])
        faults[s["fault"]] = faults.get(s["fault"], 0) + 1
        if c["explanation"]:
            kind = c["explanation"].split(" ")[0]
            explained[kind] = explained.get(kind, 0) + 1
        # the force error while active, after settling, up to a fault
        end = s["fault_cycle"] if s["fault"] != "none" else len(tr["t"])
        for i in range(len(tr["t"])):
            if i >= end or tr["t"][i] < args.settle or tr["state"][i] != "active" or math.isnan(tr["f_measured"][i]):
                continue
            e = abs(tr["f_measured"][i] - tr["f_desired"][i])
            max_err = max(max_err, e)
            sum_sq += e * e
            n_err += 1
        for link in ("sensor", "robot"):
            for k in ("lost", "late", "malformed"):
                runtime_counts[link][k] += s["packets"][link][k]
        for direction, counts in (seg["proxy"] or {}).items():
            if not isinstance(counts, dict):
                continue
            acc = injected.setdefault(direction, {})
            for k in ("received", "lost", "delayed", "duplicated", "reordered", "reorder_expired", "truncated",
                      "corrupted", "ring_full"):
                acc[k] = acc.get(k, 0) + counts.get(k, 0)
        if seg["rss_start_kb"] is not None:
            rss_growth.append(seg["rss_end_kb"] - seg["rss_start_kb"])
    periods.sort()
    out = {
        "command": " ".join(sys.argv), "elapsed_s": round(elapsed, 1), "segments": len(segments), "cycles": cycles,
        "every_cycle_in_each_trace": contiguous, "faults": faults, "fault_explanations": explained,
        "stalls_ge_ms": args.stall_ms, "stalls": stalls,
        "force_error_max_N": round(max_err, 4),
        "force_error_rms_N": round(math.sqrt(sum_sq / n_err), 4) if n_err else None,
        "rss_kb_first_start": segments[0]["rss_start_kb"] if segments else None,
        "rss_kb_last_end": segments[-1]["rss_end_kb"] if segments else None,
        "rss_growth_kb_max_per_segment": max(rss_growth) if rss_growth else None,
        "period_p99_ms": round(percentile(periods, 0.99) / 1e6, 4), "period_p99_9_ms": round(
            percentile(periods, 0.999) / 1e6, 4), "period_max_ms": round(periods[-1] / 1e6, 3) if periods else None,
        "runtime_counts": runtime_counts, "injected": injected,
        "per_segment": [{"index": g["index"], "fault": g["classified"]["fault"],
                         "explanation": g["classified"]["explanation"], "rss_kb": [g["rss_start_kb"], g["rss_end_kb"]],
                         "loop_stall_ms": g["classified"]["loop_stall_ms"],
                         "server_stall_ms": g["classified"]["server_stall_ms"],
                         "proxy_stall_ms": g["classified"]["proxy_stall_ms"]} for g in segments],
    }
    text = json.dumps(out, indent=2)
    with open(os.path.join(args.out, "soak.json"), "w") as f:
        f.write(text + "\n")
    print(text)
    ok = contiguous and explained.get("unexplained", 0) == 0 and (not rss_growth or max(rss_growth) <= 1024)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
