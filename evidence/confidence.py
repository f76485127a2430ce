"""The confidence branch of the GSN (issue 16 item 5): why the evidence under the requirement goals can
be trusted. One goal per assurance measure, each supported by the solution its run produced (MC/DC,
line and branch coverage, Frama-C EVA, mutation score, SPIN's non-vacuity witnesses and mutants), and
the counter-evidence (defeaters) of spec/defeaters.yaml attached to the element each one challenges,
with its resolution or its residual risk.

A defeater is well formed when it names an element of the argument, states the doubt, and has exactly
one of `resolution` (what answers it, with the evidence) or `residual_risk` (why what remains is
acceptable, and who carries it). A malformed or stale defeater is a gap, and so is any undeveloped
goal: the gate reports their number, which must be 0."""
import os

import yaml


def load_defeaters(root):
    path = os.path.join(root, "spec", "defeaters.yaml")
    try:
        with open(path) as f:
            return (yaml.safe_load(f) or {}).get("defeaters") or []
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: {e}") from e


def defeater_problems(defeaters, element_ids=None):
    """Malformed defeaters; with element_ids, also those challenging an element the argument lacks."""
    out, seen = [], set()
    for d in defeaters:
        did = str(d.get("id", "")).strip()
        if not did.startswith("D") or did in seen:
            out.append(f"defeater: missing or repeated id {did!r} (D<n>)")
        seen.add(did)
        for k in ("challenges", "doubt"):
            if not str(d.get(k, "")).strip():
                out.append(f"defeater {did}: no '{k}'")
        has_res, has_risk = bool(str(d.get("resolution", "")).strip()), bool(str(d.get("residual_risk", "")).strip())
        if has_res == has_risk:
            out.append(f"defeater {did}: needs exactly one of 'resolution' or 'residual_risk'")
        if element_ids is not None and d.get("challenges") and d["challenges"] not in element_ids:
            out.append(f"defeater {did}: challenges '{d['challenges']}', which is not in the argument")
    return out


def _mcdc(ev):
    m = ev.get("mcdc")
    if not isinstance(m, dict) or "groups" not in m:
        return "missing", "no build/mcdc/mcdc.json (ci/mcdc did not run)"
    txt = "; ".join(f"{g['group']} {g['percent']} % ({g['covered']}/{g['conditions']}, gate {g['minimum']} %)"
                    for g in m["groups"])
    return ("pass" if m.get("ok") else "fail"), txt


def _coverage(ev, gate):
    c = ev.get("coverage")
    if not c:
        return "missing", "no llvm-cov export (ci/mcdc did not run)"
    ok, parts = True, []
    for folder, (lmin, bmin) in gate.items():
        d = c["folders"].get(folder) or {}
        lp, bp = d.get("line_pct"), d.get("branch_pct")
        ok = ok and lp is not None and bp is not None and lp >= lmin and bp >= bmin
        parts.append(f"{folder}/ lines {lp} %, branches {bp} %")
    return ("pass" if ok else "fail"), "; ".join(parts) + " (gate 95 / 85 %)"


def _eva(ev):
    p = ev.get("prove")
    if not isinstance(p, dict) or "alarms" not in p:
        return "missing", "no build/prove/prove.json (ci/prove did not run)"
    return ("pass" if p.get("ok") else "fail"), f"{p['alarms']} alarm(s) over every input, parameter and state"


def _wp(ev):
    p = ev.get("prove")
    w = p.get("wp") if isinstance(p, dict) else None
    if not isinstance(w, dict) or "goals" not in w:
        return "missing", "no WP results in build/prove/prove.json (ci/prove did not run WP)"
    named = w.get("contracts") or []
    return (("pass" if w.get("ok") else "fail"),
            f"{w.get('proved')} / {w.get('goals')} goals proved, {sum(1 for c in named if c.get('proved'))} / "
            f"{len(named)} named contracts (latch, reaction, ranges, saturating counters)")


def _mutation(ev):
    m = ev.get("mutation")
    if not isinstance(m, dict) or "groups" not in m:
        return "missing", "no build/mutation/mutation.json (ci/mutation did not run)"
    txt = "; ".join(f"{g['name']} {g['score_pct']} % killed ({g['killed']} of {g['killed'] + g['survived']}, "
                    f"{g['equivalent']} equivalent, gate {g['gate_pct']} %)" for g in m["groups"].values())
    sample = f"sample of {m['sampled']} of {m['population']} (seed {m['seed']})"
    return ("pass" if m.get("pass") else "fail"), f"{sample}: {txt}"


def _witness(ev):
    mc = ev.get("modelcheck")
    if not isinstance(mc, dict) or "properties" not in mc:
        return "missing", "no build/modelcheck/modelcheck.json"
    # The rule of traceability.py: a safety or liveness property has a premise and needs its witness;
    # the end-state and reachability checks have none.
    props = [p for p in mc["properties"] if p.get("kind") in ("safety", "liveness")]
    reached = sum(1 for p in props if (p.get("witness") or {}).get("reachable"))
    return ("pass" if props and reached == len(props) else "fail"), f"{reached}/{len(props)} premises reachable"


def _mutants(ev):
    mc = ev.get("modelcheck")
    if not isinstance(mc, dict) or "properties" not in mc:
        return "missing", "no build/modelcheck/modelcheck.json"
    props = mc["properties"]
    killed = sum(1 for p in props if p.get("mutant_killed"))
    ok = props and killed == len(props)
    return ("pass" if ok else "fail"), f"{killed}/{len(props)} properties fail on their mutant"


MEASURES = [  # goal id, claim, [(solution id, label, function)]
    ("G_conf_mcdc", "Each condition of the decision core and monitors is shown to decide its outcome alone "
                    "(MC/DC 100 %; >= 90 % elsewhere)", [("Sn_mcdc", "MC/DC, clang 19, ci/mcdc", _mcdc)]),
    ("G_conf_coverage", "The tests execute the code of controller/ and supervisor/ (lines >= 95 %, branches >= 85 %)",
     [("Sn_coverage", "llvm-cov line and branch coverage, ci/mcdc", None)]),
    ("G_conf_rte", "The decision core has no run-time error for any input, validated parameter and state",
     [("Sn_eva", "Frama-C EVA, ci/prove", _eva)]),
    ("G_conf_invariants", "The decision core keeps its invariants for the real thresholds: a latched fault stays "
                          "latched until a reset after the quiet time, the reaction is the most severe latched one, "
                          "counters saturate, state and target stay in range",
     [("Sn_wp", "Frama-C WP proofs of the ACSL contracts, ci/prove", _wp)]),
    ("G_conf_mutation", "The tests detect injected faults (>= 90 % of non-equivalent mutants killed in the core "
                        "and monitors, >= 80 % elsewhere)",
     [("Sn_mutation", "mutation score, ci/mutation", _mutation)]),
    ("G_conf_nonvacuity", "No model-checked property holds vacuously or cannot fail",
     [("Sn_witness", "SPIN premise witnesses, ci/modelcheck", _witness),
      ("Sn_spin_mutants", "SPIN mutants, ci/modelcheck", _mutants)]),
]


def add(gsn, status, ev, defeaters, coverage_gate):
    """Adds the confidence branch under G0 and the defeaters; returns the gaps it finds."""
    gaps = []
    gsn["S_confidence"] = {"text": "Argument over the confidence in the evidence: the tests cover every condition, "
                                   "find injected faults, and no check passes vacuously", "supportedBy": []}
    gsn["G0"]["supportedBy"].append("S_confidence")
    for gid, claim, sols in MEASURES:
        gsn["S_confidence"]["supportedBy"].append(gid)
        gsn[gid] = {"text": claim, "supportedBy": []}
        status[gid] = "ok"
        for sid, label, fn in sols:
            result, detail = _coverage(ev, coverage_gate) if fn is None else fn(ev)
            gsn[gid]["supportedBy"].append(sid)
            gsn[sid] = {"text": f"{label}: {result} ({detail})"}
            status[sid] = "ok" if result == "pass" else "gap"  # the gap itself: traceability.global_gaps
    problems = defeater_problems(defeaters, set(gsn))
    gaps += [f"gsn: {p}" for p in problems]
    for d in defeaters:
        did = str(d.get("id", ""))
        if not did.startswith("D") or d.get("challenges") not in gsn:
            continue
        resolved = bool(str(d.get("resolution", "")).strip())
        how = d.get("resolution") if resolved else d.get("residual_risk")
        gsn[did] = {"text": f"{'Resolved' if resolved else 'Residual risk'}: {d['doubt']} -> {how}",
                    "challenges": d["challenges"]}
        status[did] = "resolved" if resolved else "residual"
    return gaps


def undeveloped(gsn):
    return sorted(k for k, v in gsn.items() if v.get("undeveloped"))
