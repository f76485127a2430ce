#!/usr/bin/python3
"""Compares a PIL run (emb-bench run --pil) with the host run of the same case (issue 17).

The target runs the node's own code, cross-compiled; the plant, the sensors and the metrics are
the host's. What must agree (target/README.md, "What PIL checks"):
  - the supervisor's transition sequence and the faults raised, each on the same base tick (the
    float target and the host's float32 build compute the same bits: no libm in the node's float
    path, no FMA contraction, controller/sincos.hpp; a decision one tick later is a difference in
    the node, not rounding);
  - the final state;
  - every segment's settling time within 1 ms (or both unsettled);
  - the peak force within one force-sensor LSB (30 kN / 2^12 = 7.3 N on every built-in set): a
    difference below what the node can see is not a behaviour the node chose.
Against the host's double build (the issue's "host double run"), which rounds otherwise: the same
transition and fault sequences and final state, each decision within 1 ms except the release
(GAP_RECOVERY -> RELEASED, measured: see RELEASE), settling within 1 ms, and the peak within two
LSB (either build's reading may fall on the neighbouring level).
The helpers are shared with tests/float32/compare.py (float32 against double on every scenario).
Usage: compare.py HOST.json PIL.json [--lsb-N X]; prints one line per finding, exit 1 on any.
"""
import argparse
import json
import sys

TIME_TOL_S = 1e-3  # settling times
TICK_S = 1e-4  # the base tick: decisions must fall on the same one (half a tick of slack for the float times)
LSB_N = 30000.0 / 4096  # the force sensor's resolution on every built-in set
# Decided on a signal at rest (within release_tolerance_mm, slower than release_rest_rad_s): one
# encoder count at that speed is 3.5 ms, so its time is measured against the double build, not gated.
RELEASE = "GAP_RECOVERY->RELEASED"


def transition_name(t):
    return f"{t['from']}->{t['to']}"


def fault_name(f):
    return f["code"]


def decisions(bad, kind, a, b, name, labels, tol_s, exempt=(), report=None):
    """The same decisions in the same order; each within tol_s of its twin (tol_s None: the times
    are measured only). Decisions named in exempt are measured, not gated. report (a dict) gets the
    largest gated difference as decision_diff_s and the largest exempt one as exempt_diff_s."""
    an, bn = [name(d) for d in a], [name(d) for d in b]
    if an != bn:
        bad.append(f"{kind}s differ: {labels[0]} {an} {labels[1]} {bn}")
        return
    for x, y in zip(a, b):
        dt = abs(x["t_s"] - y["t_s"])
        key = "exempt_diff_s" if name(x) in exempt else "decision_diff_s"
        if report is not None:
            report[key] = max(report.get(key, 0.0), dt)
        if key == "decision_diff_s" and tol_s is not None and dt > tol_s:
            bad.append(f"{kind} {name(x)} at {x['t_s']:.4f} s on the {labels[0]}, {y['t_s']:.4f} s on the {labels[1]}")


def outcome(bad, a, b, labels, settle_tol_s, peak_tol_n, report=None):
    """The same final state and segments; settling times within settle_tol_s (None: measured only)
    and the peak force within peak_tol_n. report gets settling_diffs_s and peak_diff_N."""
    if a["final_state"] != b["final_state"]:
        bad.append(f"final state {a['final_state']} on the {labels[0]}, {b['final_state']} on the {labels[1]}")
    if len(a["segments"]) != len(b["segments"]):
        bad.append("a different number of segments")
    settle = []
    for i, (x, y) in enumerate(zip(a["segments"], b["segments"])):
        sa, sb = x.get("settling_time_s"), y.get("settling_time_s")
        if (sa is None) != (sb is None):
            bad.append(f"segment {i} settles on one only ({sa} s on the {labels[0]}, {sb} s on the {labels[1]})")
        elif sa is not None:
            settle.append(abs(sa - sb))
            if settle_tol_s is not None and settle[-1] > settle_tol_s + 1e-9:
                bad.append(f"segment {i}: settling {sa} s on the {labels[0]}, {sb} s on the {labels[1]}")
    dp = abs(a["peak_force_N"] - b["peak_force_N"])
    if dp > peak_tol_n:
        bad.append(f"peak force {a['peak_force_N']:.1f} N on the {labels[0]}, {b['peak_force_N']:.1f} N on the "
                   f"{labels[1]} ({dp:.2f} N > {peak_tol_n:.2f} N)")
    if report is not None:
        report["settling_diffs_s"] = settle
        report["peak_diff_N"] = dp


def compare(host, pil, lsb_n):
    """The target against the host's float32 build: the same decisions on the same tick."""
    bad = []
    labels = ("host", "target")
    decisions(bad, "transition", host["transitions"], pil["transitions"], transition_name, labels, TICK_S / 2)
    decisions(bad, "fault", host["faults"], pil["faults"], fault_name, labels, TICK_S / 2)
    outcome(bad, host, pil, labels, TIME_TOL_S, lsb_n)
    return bad


def compare_double(double, pil, lsb_n):
    """The target against the host's double build: (findings, the measured differences)."""
    bad, rep = [], {}
    labels = ("double host", "target")
    decisions(bad, "transition", double["transitions"], pil["transitions"], transition_name, labels,
              TIME_TOL_S + 1e-9, exempt=(RELEASE,), report=rep)
    decisions(bad, "fault", double["faults"], pil["faults"], fault_name, labels, TIME_TOL_S + 1e-9, report=rep)
    outcome(bad, double, pil, labels, TIME_TOL_S, 2 * lsb_n, rep)
    return bad, rep


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("host")
    ap.add_argument("pil")
    ap.add_argument("--lsb-N", type=float, default=LSB_N, help="force-sensor LSB (default 30 kN / 2^12)")
    ap.add_argument("--double", action="store_true", help="HOST.json is the double build's run")
    a = ap.parse_args()
    try:
        with open(a.host) as f:
            host = json.load(f)
        with open(a.pil) as f:
            pil = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        print(f"compare.py: {e}", file=sys.stderr)
        return 2
    bad = compare_double(host, pil, a.lsb_N)[0] if a.double else compare(host, pil, a.lsb_N)
    for b in bad:
        print(f"  {host['scenario']} {host['controller']} {host['loops']}: {b}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
