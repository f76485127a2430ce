#!/usr/bin/python3
"""Reads Frama-C WP's log of ci/prove and gates it: frama-c exited 0, every goal proved (WP's
"Proved goals: N / N"), no goal reported failed, and every contract the safety case relies on was
among the proved goals (a deleted or renamed contract fails the gate, it does not vanish). Merges a
"wp" section into the JSON summary eva_gate.py wrote (build/prove/prove.json): goals per prover,
time, the model, the contracts. Usage: wp_gate.py LOG --status N --seconds S --merge FILE"""
import argparse
import json
import re
import sys

# The post-conditions the safety case names (spec/prove/README.md; spec/defeaters.yaml D1):
# function -> ensures label. WP names a goal typed_caveat_real_<function>_ensures_<label>[_partN].
REQUIRED = {
    "emb_sup_core_step": ["state_kept", "state_in_range", "fault_holds", "latch_until_reset",
                          "reaction_most_severe", "bridge_off_applied", "demand_in_range", "target_in_range",
                          "estimate_when_healthy"],
    "debounceMonitors": ["counters_saturate"],
    "countTime": ["counters_saturate"],
    "transition": ["state_kept", "state_in_range", "fault_holds", "latch_until_reset"],
}
GOAL = re.compile(r"^\[wp\] \[([^\]]+)\] Goal (\S+)(?: : (\w+))?", re.M)
PROVER = re.compile(r"^  ([A-Za-z][A-Za-z0-9 .]*?):\s+(\d+)\b", re.M)


def parse(text):
    """(proved, total, per_prover, goals): goals maps a goal name to 'Valid' or the failure."""
    m = re.search(r"Proved goals:\s+(\d+)\s*/\s*(\d+)", text)
    proved, total = (int(m.group(1)), int(m.group(2))) if m else (None, None)
    per_prover = {}
    if m:
        for pm in PROVER.finditer(text[m.end():m.end() + 2000]):
            per_prover[pm.group(1).strip()] = int(pm.group(2))
            # The summary block ends at the first line that is not a prover line.
    goals = {}
    for g in GOAL.finditer(text):
        tag, name, verdict = g.group(1), g.group(2), g.group(3)
        goals[name] = "Valid" if tag != "Failed" and verdict == "Valid" else (verdict or tag)
    return proved, total, per_prover, goals


def unproved_premises(source):
    """ACSL that WP takes without proof: an axiom or an admit clause. A
    contract resting on one would pass the gate with nothing shown."""
    annotations = " ".join(re.findall(r"/\*@.*?\*/|//@[^\n]*", source, flags=re.S))
    return sorted(set(re.findall(r"\b(axiom|axiomatic|admit)\b", annotations)))


def check(text, status, source=""):
    proved, total, per_prover, goals = parse(text)
    problems = []
    for word in unproved_premises(source):
        problems.append(f"the source's ACSL uses '{word}': a premise WP does not prove")
    if status != 0:
        problems.append(f"frama-c exited {status}")
    if total is None:
        problems.append("no 'Proved goals' summary in the log (WP did not finish)")
    elif proved != total:
        problems.append(f"{total - proved} of {total} goals not proved")
    failed = sorted(n for n, v in goals.items() if v != "Valid")
    if failed:
        problems.append("not proved: " + ", ".join(failed[:12]) + (" ..." if len(failed) > 12 else ""))
    contracts = []
    for fn, labels in REQUIRED.items():
        for label in labels:
            prefix = f"typed_caveat_real_{fn}_ensures_{label}"
            mine = {n: v for n, v in goals.items() if n == prefix or n.startswith(prefix + "_part")}
            ok = bool(mine) and all(v == "Valid" for v in mine.values())
            contracts.append({"function": fn, "ensures": label, "goals": len(mine), "proved": ok})
            if not mine:
                problems.append(f"contract {fn} ensures {label}: no such goal (deleted or renamed?)")
    rte = sum(1 for n in goals if "_assert_rte_" in n)
    return {"tool": "Frama-C WP", "code": "supervisor/src/supervisor_core.c", "goals": total, "proved": proved,
            "per_prover": per_prover, "rte_goals": rte, "contracts": contracts,
            "model": "Caveat+real (floats as reals; pointer parameters separated)",
            "options": "-wp -wp-rte -warn-unsigned-overflow -wp-model Caveat+real -wp-prover z3,cvc4 "
                       "-wp-timeout 10 -wp-auto wp:range,wp:split",
            "problems": problems, "ok": not problems}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("--status", type=int, required=True)
    ap.add_argument("--seconds", type=int, default=0)
    ap.add_argument("--merge", required=True, help="prove.json from eva_gate.py")
    ap.add_argument("--source", required=True, help="the C file whose ACSL WP proved")
    a = ap.parse_args()
    try:
        text = open(a.log).read()
        source = open(a.source).read()
        summary = json.load(open(a.merge))
    except (OSError, ValueError) as e:
        print(f"wp_gate: {e}", file=sys.stderr)
        return 2
    wp = check(text, a.status, source)
    wp["seconds"] = a.seconds
    summary["wp"] = wp
    summary["ok"] = bool(summary.get("ok")) and wp["ok"]
    summary["problems"] = list(summary.get("problems") or []) + [f"WP: {p}" for p in wp["problems"]]
    with open(a.merge, "w") as f:
        json.dump(summary, f, indent=1)
    for p in wp["problems"]:
        print(f"ci/prove: WP: {p}")
    provers = ", ".join(f"{k} {v}" for k, v in wp["per_prover"].items())
    print(f"ci/prove: WP over emb_sup_core_step and its helpers: {wp['proved']} / {wp['goals']} goals proved "
          f"({provers}), {sum(c['proved'] for c in wp['contracts'])} / {len(wp['contracts'])} named contracts "
          f"({a.seconds} s): {'passed' if wp['ok'] else 'FAILED'}")
    return 0 if wp["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
