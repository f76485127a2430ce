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
Usage: compare.py HOST.json PIL.json [--lsb-N X]; prints one line per finding, exit 1 on any.
"""
import argparse
import json
import sys

TIME_TOL_S = 1e-3  # settling times
TICK_S = 1e-4  # the base tick: decisions must fall on the same one (half a tick of slack for the float times)


def decisions(bad, kind, host, pil, name):
    """The same decisions in the same order, each on the same base tick."""
    hn, pn = [name(d) for d in host], [name(d) for d in pil]
    if hn != pn:
        bad.append(f"{kind}s differ: host {hn} target {pn}")
        return
    for a, b in zip(host, pil):
        if abs(a["t_s"] - b["t_s"]) > TICK_S / 2:
            bad.append(f"{kind} {name(a)} at {a['t_s']} s on the host, {b['t_s']} s on the target")


def compare(host, pil, lsb_n):
    bad = []
    decisions(bad, "transition", host["transitions"], pil["transitions"], lambda t: f"{t['from']}->{t['to']}")
    decisions(bad, "fault", host["faults"], pil["faults"], lambda f: f["code"])
    if host["final_state"] != pil["final_state"]:
        bad.append(f"final state {host['final_state']} on the host, {pil['final_state']} on the target")
    if len(host["segments"]) != len(pil["segments"]):
        bad.append("a different number of segments")
    for i, (a, b) in enumerate(zip(host["segments"], pil["segments"])):
        sa, sb = a.get("settling_time_s"), b.get("settling_time_s")
        if (sa is None) != (sb is None) or (sa is not None and abs(sa - sb) > TIME_TOL_S):
            bad.append(f"segment {i}: settling {sa} s on the host, {sb} s on the target")
    dp = abs(host["peak_force_N"] - pil["peak_force_N"])
    if dp > lsb_n:
        bad.append(f"peak force {host['peak_force_N']:.1f} N on the host, {pil['peak_force_N']:.1f} N on the target "
                   f"({dp:.2f} N > one LSB, {lsb_n:.2f} N)")
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("host")
    ap.add_argument("pil")
    ap.add_argument("--lsb-N", type=float, default=30000.0 / 4096, help="force-sensor LSB (default 30 kN / 2^12)")
    a = ap.parse_args()
    try:
        with open(a.host) as f:
            host = json.load(f)
        with open(a.pil) as f:
            pil = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        print(f"compare.py: {e}", file=sys.stderr)
        return 2
    bad = compare(host, pil, a.lsb_N)
    for b in bad:
        print(f"  {host['scenario']} {host['controller']} {host['loops']}: {b}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
