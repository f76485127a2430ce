#!/usr/bin/python3
"""The closed loop's results before and after a speed-up (issue 18 item 3).

`--write` runs every built-in scenario x family x loop structure on the calibrated set (default seed)
and stores each run's metrics JSON (emb-bench run --json, wall time left out) in one golden file;
the default mode runs the same cases on the present build and compares every field with the golden
one. The golden file in the repository (tests/throughput/golden_calibrated.json) was written by the
build before the closed-loop speed-up (b01b706, 2026-12-19), so this check is "the metrics of every
built-in scenario before and after, within a stated tolerance". Rewritten once since, on purpose:
by the build that added the online contact tracking (issue 19 item 5), which moves every learned
contact after the first apply (contact_error_mm) and adds the wear_* runs; up to e189ad0 the build
still matched the speed-up's golden file. Rewritten a second time by the build that brakes on the
force estimate after a dead force sensor (FORCE_BY_ESTIMATE, issue 19 item 4): only the runs of
fault_force_dropout and fault_force_stuck changed (their reaction, forces and, for stuck, no second
FORCE_IMPLAUSIBLE latch on the sensor already found dead); every other run matched the file before.
Rewritten a third time by the build whose contact tracking takes a running mean's gain after a whole
or capped step (issue 19 item 6): only wear_stale_calibration changed (pid/multi and pid/single; the
later applies' curve moved by more of the fit); every other run matched the file before.

Tolerances (what fails, exit 1):
  - strings, booleans, list lengths, null against a number: must be equal (the same decisions, the
    same fault codes, the same final state, the same segments);
  - decision times (transitions, faults, fault detections and latencies, derate starts, supply
    events) and every other time: within 1 ms, except GAP_RECOVERY -> RELEASED, within 3.5 ms (one
    encoder count at the rest speed, tests/float32/compare.py: a decision on a signal at rest);
  - forces (peak_force_N, segment from/to): within two force-sensor LSB, 14.6 N; the IAE within
    0.5 % + 1 N s; chattering within 5 % + 1 N; percentages (overshoot, steady-state, RMS and peak
    errors) within 0.1 percentage point;
  - currents 0.05 A, temperatures 0.01 K, voltages 0.01 V, energies 1 % + 0.01 J, mm 0.001 mm;
  - integers (band entries, sim steps): equal.
The speed-up changes floating-point rounding only (cached cos/sin, reciprocals instead of divisions),
so nearly every field is equal to the last digits; the tolerances are there for the rare reading
that falls on the neighbouring sensor level and moves a decision by a tick. The largest difference
per field is printed (and written with --report).

Usage: golden.py [--bench BIN] [--golden FILE] [--write] [--report FILE] [--scenario S ...]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FAMILIES = ("pid", "fuzzy-pid", "vuf-pid")
LOOPS = ("multi", "single")
LSB_N = 30000.0 / 4095.0
RELEASE_TOL_S = 3.5e-3
IGNORED = {"wall_time_s"}
sys.path.insert(0, os.path.join(ROOT, "tests"))
import bench_scenarios  # noqa: E402 (found through the path set just above)


def run_case(bench, case, tmp):
    sc, fam, loops = case
    path = os.path.join(tmp, f"{sc}_{fam}_{loops}.json")
    p = subprocess.run([bench, "run", "--scenario", sc, "--controller", fam, "--loops", loops, "--params",
                        "calibrated", "--json", path], capture_output=True, text=True)
    if p.returncode != 0:
        return None, f"run failed (exit {p.returncode}): {p.stderr.strip()[-300:]}"
    with open(path) as f:
        m = json.load(f)
    for k in IGNORED:
        m.pop(k, None)
    return m, None


def tolerance(key, parent):
    """(absolute, relative) tolerance of a numeric field, by its name (see the module's docstring)."""
    if key in ("band_entries", "sim_steps"):
        return 0.0, 0.0
    if key in ("chattering_N",):
        return 1.0, 0.05
    if key == "iae_N_s":
        return 1.0, 0.005
    if key.endswith("_pct"):
        return 0.1, 0.0
    if key.endswith("_N"):
        return 2 * LSB_N, 0.0
    if key.endswith("_A"):
        return 0.05, 0.0
    if key.endswith("_C"):
        return 0.01, 0.0
    if key.endswith("_V"):
        return 0.01, 0.0
    if key.endswith("_J"):
        return 0.01, 0.01
    if key.endswith("_mm"):
        return 0.001, 0.0
    if key.endswith("_s"):
        if parent.get("from") == "GAP_RECOVERY" and parent.get("to") == "RELEASED":
            return RELEASE_TOL_S + 1e-9, 0.0
        return 1e-3 + 1e-9, 0.0
    return 0.0, 0.0


def compare(old, new, path, bad, worst):
    """Walks two metrics trees; appends findings to bad and the largest difference per key to worst."""
    if isinstance(old, dict) and isinstance(new, dict):
        if set(old) != set(new):
            bad.append(f"{path}: fields {sorted(set(old) ^ set(new))} added or removed")
            return
        for k in sorted(old):
            a, b = old[k], new[k]
            if isinstance(a, (int, float)) and not isinstance(a, bool) and isinstance(b, (int, float)) \
                    and not isinstance(b, bool):
                abs_tol, rel_tol = tolerance(k, old)
                d = abs(a - b)
                worst[k] = max(worst.get(k, 0.0), d)
                if d > abs_tol + rel_tol * abs(a):
                    bad.append(f"{path}.{k}: {a} before, {b} after (tolerance {abs_tol:g} + {rel_tol:g} x)")
            else:
                compare(a, b, f"{path}.{k}", bad, worst)
    elif isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            bad.append(f"{path}: {len(old)} entries before, {len(new)} after")
            return
        for i, (a, b) in enumerate(zip(old, new)):
            compare(a, b, f"{path}[{i}]", bad, worst)
    elif old != new:
        bad.append(f"{path}: {old!r} before, {new!r} after")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default=os.path.join(ROOT, "build/release/testbench/emb-bench"))
    ap.add_argument("--golden", default=os.path.join(ROOT, "tests/throughput/golden_calibrated.json"))
    ap.add_argument("--write", action="store_true", help="write the golden file from this build")
    ap.add_argument("--report", help="write the largest difference per field here (JSON)")
    ap.add_argument("--scenario", nargs="*", help="default: every built-in scenario")
    a = ap.parse_args()
    if not os.access(a.bench, os.X_OK):
        print(f"golden.py: no emb-bench at {a.bench}", file=sys.stderr)
        return 2
    names = a.scenario or bench_scenarios.builtin_scenarios(a.bench, "golden.py")
    cases = [(s, f, lp) for s in names for f in FAMILIES for lp in LOOPS]
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max_workers=2) as ex:
        results = list(ex.map(lambda c: run_case(a.bench, c, tmp), cases))
    errors = [f"{' '.join(c)}: {e}" for c, (_, e) in zip(cases, results) if e]
    if errors:
        print("\n".join(errors), file=sys.stderr)
        return 1
    runs = {"/".join(c): m for c, (m, _) in zip(cases, results)}
    if a.write:
        with open(a.golden, "w") as f:
            json.dump({"cases": runs}, f, separators=(",", ":"), sort_keys=True)
            f.write("\n")
        print(f"golden.py: wrote {len(runs)} cases to {a.golden}")
        return 0
    with open(a.golden) as f:
        golden = json.load(f)["cases"]
    bad, worst = [], {}
    missing = [k for k in runs if k not in golden]
    if missing:
        bad.append(f"cases without a golden run: {missing[:5]} "
                   "(re-write the golden file only from the build before a change)")
    for key, m in runs.items():
        if key in golden:
            compare(golden[key], m, key, bad, worst)
    print(f"golden.py: {len(runs)} cases against {a.golden}; largest difference per field:")
    for k in sorted(worst):
        print(f"  {k}: {worst[k]:.3g}")
    if a.report:
        with open(a.report, "w") as f:
            json.dump({"cases": len(runs), "findings": bad, "largest_difference": worst}, f, indent=1)
    for b in bad[:40]:
        print(f"  FAIL {b}")
    if bad:
        print(f"golden.py: {len(bad)} differences beyond tolerance")
        return 1
    print("golden.py: every field within tolerance")
    return 0


if __name__ == "__main__":
    sys.exit(main())
