#!/usr/bin/python3
"""Model-checks the real supervisor decision code with SPIN (spec/supervisor.pml).

Builds pan with supervisor/src/supervisor_core.c (and once per mutant, spec/mutants/mutant_n.patch), runs
every property, then every mutant against the property it must break. Prints a table, writes the
same as JSON, and exits 1 on any violation, any search that was not exhaustive, or any surviving
mutant; 2 when a tool is missing. Standard library only."""
import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEPTH = 1000000

# name, kind, mutant that must break it, requirement, what it says
PROPERTIES = [
    ("no_force_without_contact", "safety", 1, "SUP-010", "demand FORCE only with contact"),
    ("fault_left_only_by_reset", "safety", 2, "SUP-011", "FAULT left only by a valid reset after the quiet time"),
    ("fault_within_debounce", "safety", 3, "SUP-012", "a condition held for its debounce time is in FAULT"),
    ("released_only_via_recovery", "safety", 4, "SUP-013",
     "RELEASED never straight from GAP_ELIMINATION/FORCE_TRACKING"),
    ("apply_reaches_force_tracking", "liveness", 5, "SUP-015", "a fault-free apply reaches FORCE_TRACKING"),
    ("target_bounded", "safety", 6, "SUP-016", "force target within [0, max_target_N]"),
    ("severe_fault_bridge_off", "safety", 7, "SUP-017", "a BRIDGE_OFF fault switches the bridge off"),
    ("released_force_faults", "safety", 11, "SUP-030", "force or contact while RELEASED, held, is in FAULT (SG2)"),
    ("released_force_retracts", "safety", 12, "SUP-030", "FORCE_RELEASED latched: retract beyond the release position"),
    ("over_temperature_bridge_off", "safety", 13, "SUP-031",
     "OVER_TEMPERATURE latched: the bridge is off, whatever else is latched or held"),
    ("estimate_only_when_healthy", "safety", 14, "SUP-034",
     "FORCE_BY_ESTIMATE only with a healthy estimate, never after a loss in this FAULT"),
    ("sensor_dead_brakes_on_estimate", "safety", 15, "SUP-034",
     "a dead force sensor with a healthy estimate brakes on the estimate"),
    ("release_reaches_released", "liveness", 8, "SUP-014", "a fault-free release reaches RELEASED"),
    ("valid_end_states", "endstates", 10, "SUP-019", "no invalid end state (no undefined state id, no deadlock)"),
    ("all_states_reachable", "reach", 9, "SUP-018", "every supervisor state is reachable"),
]
STATES = ["init", "calibrating", "released", "gap_elimination", "force_tracking", "gap_recovery", "fault"]
# Non-vacuity (issue 16 item 4): each safety and liveness property's premise, which the model must
# be able to reach (ltl witness_<property> in spec/supervisor.pml claims it never holds, and must
# be violated); the trail is kept as build/modelcheck/witness_<property>.trail.
PREMISES = {
    "no_force_without_contact": "the core demands FORCE",
    "fault_left_only_by_reset": "FAULT is left",
    "fault_within_debounce": "a condition is held for its debounce time",
    "released_only_via_recovery": "the brake enters RELEASED",
    "release_reaches_released": "a fault-free release phase begins",
    "apply_reaches_force_tracking": "a fault-free apply phase begins",
    "target_bounded": "FORCE with the target clamped to max_target_N (an over-range apply)",
    "severe_fault_bridge_off": "a BRIDGE_OFF fault is latched",
    "released_force_faults": "force while RELEASED is held for its debounce time",
    "released_force_retracts": "FORCE_RELEASED is latched, no BRIDGE_OFF fault, calibrated, in FAULT",
    "over_temperature_bridge_off": "OVER_TEMPERATURE is latched",
    "estimate_only_when_healthy": "the core demands FORCE_BY_ESTIMATE",
    "sensor_dead_brakes_on_estimate": "FAULT, calibrated, only dead-sensor faults latched, the estimate healthy",
}


def run(cmd, cwd, timeout=1800):
    t0 = time.monotonic()
    p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout)
    return p.returncode, p.stdout, time.monotonic() - t0


def parse_pan(out):
    def grab(pattern, default=None, conv=int):
        m = re.search(pattern, out)
        return conv(m.group(1)) if m else default
    unreached = []
    # Only the environment's code: the never claims' own unreached lines are SPIN's plumbing, and
    # the env's "-end-" is expected (its do-loop never ends).
    for block in re.finditer(r"unreached in proctype (\S+)\n((?:\t.*\n)*)", out):
        for line in block.group(2).splitlines():
            line = line.strip()
            if line and not line.startswith("(") and '"-end-"' not in line:
                unreached.append(f"{block.group(1)}: {line}")
    return {
        "errors": grab(r"errors: (\d+)", -1),
        "states": grab(r"(\d+) states, stored", 0),
        "depth": grab(r"depth reached (\d+)", 0),
        "not_completed": "Search not completed" in out and "errors: 0" in out,
        "depth_too_small": "max search depth too small" in out,
        "unreached": unreached,
    }


def build(workdir, mutant, noclaim):
    """Compiles one pan; returns its path."""
    tag = f"m{mutant}{'_noclaim' if noclaim else ''}"
    inc = os.path.join(ROOT, "supervisor", "include")
    real_inc = os.path.join(ROOT, "controller", "include")  # emb/controller/real.h: emb_real
    core_o = os.path.join(workdir, f"core_m{mutant}.o")
    # Always rebuilt: a stale object would check old code. A mutant is the production source with
    # spec/mutants/mutant_<n>.patch applied to a copy (no mutant lives in the production source); a
    # patch that no longer applies exactly is an error, not a skipped mutant.
    src = os.path.join(ROOT, "supervisor", "src", "supervisor_core.c")
    if mutant != 0:
        tree = os.path.join(workdir, f"mutant_{mutant}")
        os.makedirs(os.path.join(tree, "supervisor", "src"), exist_ok=True)
        shutil.copy(src, os.path.join(tree, "supervisor", "src"))
        patch = os.path.join(ROOT, "spec", "mutants", f"mutant_{mutant}.patch")
        rc, out, _ = run(["patch", "-p1", "-F0", "-s", "--no-backup-if-mismatch", "-i", patch], tree)
        if rc != 0:
            sys.exit(f"ci/modelcheck: {os.path.relpath(patch, ROOT)} does not apply to supervisor_core.c:\n{out}")
        src = os.path.join(tree, "supervisor", "src", "supervisor_core.c")
    rc, out, _ = run(["gcc", "-O2", "-std=c99", "-pedantic-errors", f"-I{inc}", f"-I{real_inc}", "-c", src,
                      "-o", core_o], workdir)
    if rc != 0:
        sys.exit(f"ci/modelcheck: compiling the supervisor (mutant {mutant}) failed:\n{out}")
    exe = os.path.join(workdir, f"pan_{tag}")
    flags = ["-DNOCLAIM"] if noclaim else []
    rc, out, _ = run(["gcc", "-O2", f"-I{inc}", f"-I{real_inc}", "-DMEMLIM=8192", *flags, "-o", exe, "pan.c", core_o,
                      "-lm"], workdir)
    if rc != 0:
        sys.exit(f"ci/modelcheck: compiling pan ({tag}) failed:\n{out}")
    return exe


def check(workdir, exe, kind, claim):
    args = [exe, f"-m{DEPTH}"]
    if kind == "liveness":
        args.append("-a")
    if claim:
        args += ["-N", claim]
    rc, out, secs = run(args, workdir)
    r = parse_pan(out)
    r["seconds"] = round(secs, 2)
    r["exhaustive"] = r["errors"] == 0 and not r["not_completed"] and not r["depth_too_small"]
    return r


def witness(workdir, exe, name):
    """Runs witness_<name>; the premise is reachable when the claim is violated. Sequential: pan
    writes its trail to supervisor.pml.trail, kept under the witness's name."""
    trail = os.path.join(workdir, "supervisor.pml.trail")
    if os.path.exists(trail):
        os.remove(trail)
    r = check(workdir, exe, "safety", f"witness_{name}")
    kept = None
    if r["errors"] > 0 and os.path.exists(trail):
        kept = f"witness_{name}.trail"
        os.replace(trail, os.path.join(workdir, kept))
        with open(os.path.join(workdir, kept)) as f:
            steps = sum(1 for _ in f)
    return {"premise": PREMISES[name], "reachable": r["errors"] > 0 and kept is not None,
            "trail": os.path.join("build", "modelcheck", kept) if kept else None,
            "trail_steps": steps if kept else None, "seconds": r["seconds"]}


def evaluate(workdir, pans, prop, mutant):
    """One property on the real code (mutant 0) or on a mutant; returns a result row."""
    name, kind, _, req, _ = prop
    exe = pans[(mutant, kind == "endstates")]
    if kind == "reach":
        runs = [check(workdir, exe, "safety", f"reach_{s}") for s in STATES]
        witnessed = [s for s, r in zip(STATES, runs) if r["errors"] > 0]
        unreachable = [s for s in STATES if s not in witnessed]
        row = {"states": max(r["states"] for r in runs), "depth": max(r["depth"] for r in runs),
               "seconds": round(sum(r["seconds"] for r in runs), 2), "unreachable": unreachable,
               "violated": bool(unreachable), "exhaustive": True, "unreached": []}
        return row
    r = check(workdir, exe, kind, None if kind == "endstates" else name)
    r["violated"] = r["errors"] != 0
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build", "modelcheck"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-mutants", action="store_true", help="skip the non-vacuity runs")
    a = ap.parse_args()
    for tool in ("spin", "gcc", "patch"):
        if shutil.which(tool) is None:
            print(f"ci/modelcheck: '{tool}' not found (run ci/deps)", file=sys.stderr)
            return 2
    os.makedirs(a.build_dir, exist_ok=True)
    shutil.copy(os.path.join(ROOT, "spec", "supervisor.pml"), a.build_dir)
    rc, out, _ = run(["spin", "-a", "supervisor.pml"], a.build_dir)
    if rc != 0:
        print(f"ci/modelcheck: spin -a failed:\n{out}", file=sys.stderr)
        return 1
    needed = {(0, False), (0, True)}
    if not a.no_mutants:
        needed |= {(p[2], p[1] == "endstates") for p in PROPERTIES}
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        futs = {k: pool.submit(build, a.build_dir, k[0], k[1]) for k in sorted(needed)}
        pans = {k: f.result() for k, f in futs.items()}
        jobs = {(p[0], 0): pool.submit(evaluate, a.build_dir, pans, p, 0) for p in PROPERTIES}
        if not a.no_mutants:
            jobs.update({(p[0], p[2]): pool.submit(evaluate, a.build_dir, pans, p, p[2]) for p in PROPERTIES})
        res = {k: f.result() for k, f in jobs.items()}
    witnesses = {name: witness(a.build_dir, pans[(0, False)], name) for name in PREMISES}

    rows, failures = [], []
    for name, kind, mutant, req, text in PROPERTIES:
        r = res[(name, 0)]
        ok = (not r["violated"]) and r["exhaustive"]
        result = "pass" if ok else ("violated" if r["violated"] else "not exhaustive")
        if not ok:
            unreachable = f" (unreachable: {r['unreachable']})" if r.get("unreachable") else ""
            failures.append(f"{name}: {result}{unreachable}")
        row = {"property": name, "requirement": req, "kind": kind, "description": text, "result": result,
               "errors": r.get("errors", 0), "states_stored": r["states"], "depth_reached": r["depth"],
               "seconds": r["seconds"], "exhaustive": r["exhaustive"], "unreached_code": r["unreached"],
               "mutant": mutant}
        if name in PREMISES:
            row["witness"] = witnesses[name]
            if not witnesses[name]["reachable"]:
                failures.append(f"{name}: vacuous, its premise ({PREMISES[name]}) is unreachable")
        if not a.no_mutants:
            m = res[(name, mutant)]
            row["mutant_killed"] = bool(m["violated"])
            if not m["violated"]:
                failures.append(f"{name}: mutant {mutant} survived")
        rows.append(row)

    print(f"{'property':30} {'kind':9} {'result':8} {'states':>9} {'depth':>6} {'s':>6}  {'mutant':13} witness")
    for r in rows:
        mk = "-" if a.no_mutants else f"{r['mutant']} {'killed' if r['mutant_killed'] else 'SURVIVED'}"
        w = r.get("witness")
        wk = "-" if w is None else (f"{w['trail_steps']}-step trail" if w["reachable"] else "NONE (vacuous)")
        print(f"{r['property']:30} {r['kind']:9} {r['result']:8} {r['states_stored']:>9} {r['depth_reached']:>6} "
              f"{r['seconds']:>6.1f}  {mk:13} {wk}")
    unreached = res[("valid_end_states", 0)]["unreached"]
    print("SPIN unreached code in env:" if unreached else "SPIN unreached code in env: none (besides the loop's end)")
    for u in unreached:
        print(f"  {u}")
    mutants_killed = sum(1 for r in rows if r.get("mutant_killed"))
    report = {"tool": subprocess.run(["spin", "-V"], stdout=subprocess.PIPE, text=True).stdout.strip(),
              "model": "spec/supervisor.pml", "code": "supervisor/src/supervisor_core.c",
              "properties": rows, "mutants_run": 0 if a.no_mutants else len(rows),
              "mutants_killed": mutants_killed, "witnesses": witnesses,
              "unreached_code": res[("valid_end_states", 0)]["unreached"],
              "passed": not failures, "failures": failures}
    path = os.path.join(a.build_dir, "modelcheck.json")
    with open(path + ".tmp", "w") as f:
        json.dump(report, f, indent=2)
    os.replace(path + ".tmp", path)
    print(f"ci/modelcheck: wrote {os.path.relpath(path, ROOT)}")
    if failures:
        print("ci/modelcheck: FAILED\n  " + "\n  ".join(failures))
        return 1
    print(f"ci/modelcheck: {len(rows)} properties pass, exhaustive; {mutants_killed} of {len(rows)} mutants killed; "
          f"{sum(1 for w in witnesses.values() if w['reachable'])} of {len(witnesses)} premises witnessed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
