"""Traceability and gating: requirement -> verifications -> result -> artefact, and the gaps.

A verification passes only on evidence of this run: a test tag carried by a compiled test whose
JUnit result passed in every preset that ran it (Release and ASan); a property that passed with its
cases counted; a model-check property that passed exhaustively and whose mutant was killed; a
can-vm-test check that passed; a fuzz target that ran with executions and no crash; a ci/pil
scenario whose six family x loop-structure pairs all agree with the host (its float32 twin and its
double run); the float32-vs-double comparison of ci/float32 with no failed case and every built-in
scenario run for all six family x loop-structure pairs. A review points
at a document and a section that exist; it is listed as a review, never as a test."""
import os
import re

KINDS = ("tests", "properties", "modelcheck", "integration", "fuzz", "pil", "float32", "review")
COVERAGE_GATE = {"controller": (95.0, 85.0), "supervisor": (95.0, 85.0)}  # line %, branch % (llvm-cov, ci/mcdc)


def _tests(tag, ev):
    carriers = []
    for binary, cases in (ev["tags"] or {}).items():
        for name, tags in (cases or {}).items():
            if tag in tags:
                carriers.append((binary, name))
    if not carriers:
        return "missing", f"no compiled test carries {tag}", [], []
    fails, notrun, arts = [], [], set()
    for binary, name in carriers:
        ran = False
        for preset in ("release", "asan"):
            r = ev["junit"].get((preset, binary, name))
            if r is None:
                continue
            ran = True
            arts.add(f"build/{r['file']}")
            if r["result"] != "pass":
                fails.append(f"{preset}: {name}")
        if not ran:
            notrun.append(name)
    cases = [n for _, n in carriers]
    if fails:
        return "fail", "failed: " + "; ".join(fails), cases, sorted(arts)
    if notrun:
        return "fail", "no JUnit result (not run): " + "; ".join(notrun), cases, sorted(arts)
    return "pass", f"{len(carriers)} test case(s) passed", cases, sorted(arts)


def _property(name, ev):
    rows = [p for p in ev["properties"] if p["name"] == name]
    if not rows:
        return "missing", f"no property test named '{name}'", [], []
    ran = [p for p in rows if p["result"] != "not run"]
    if not ran:
        return "fail", "property not run", [], []
    bad = [p for p in ran if p["result"] != "pass" or not p["cases"]]
    arts = sorted({f"build/{p['junit']}" for p in ran if p["junit"]})
    if bad:
        b = bad[0]
        return "fail", f"{b['preset']}: {b['result']} after {b['cases']} cases, seed {b['seed']}", [], arts
    detail = ", ".join(f"{p['preset']} {p['cases']} cases seed {p['seed']}" for p in ran)
    return "pass", detail, [], arts


def _modelcheck(name, ev):
    mc = ev["modelcheck"]
    if not mc or "properties" not in mc:
        return "fail", "no build/modelcheck/modelcheck.json (ci/modelcheck did not run)", [], []
    row = next((r for r in mc["properties"] if r["property"] == name), None)
    if row is None:
        return "missing", f"model-check property '{name}' not in modelcheck.json", [], []
    ok = row["result"] == "pass" and row.get("exhaustive") and row.get("mutant_killed", False)
    # A property with a premise must have a witness that the premise is reachable (non-vacuity).
    w = row.get("witness")
    if row["kind"] in ("safety", "liveness") and not (w and w.get("reachable")):
        ok = False
    detail = (f"{row['result']}, {row['states_stored']} states, depth {row['depth_reached']}, "
              f"{'exhaustive' if row.get('exhaustive') else 'NOT exhaustive'}, mutant {row.get('mutant')} "
              f"{'killed' if row.get('mutant_killed') else 'SURVIVED'}")
    if row["kind"] in ("safety", "liveness"):
        detail += (f", premise witnessed ({w['trail_steps']}-step trail)" if w and w.get("reachable")
                   else ", premise NOT witnessed (vacuous?)")
    return ("pass" if ok else "fail"), detail, [], ["build/modelcheck/modelcheck.json"]


def _integration(name, ev):
    vm = ev["integration"]
    if not vm or "checks" not in vm:
        return "fail", "no build/can-vm/vm_checks.json (ci/can-vm-test did not run)", [], []
    row = next((c for c in vm["checks"] if c["check"] == name), None)
    if row is None:
        return "missing", f"no ci/can-vm-test check '{name}' in vm_checks.json", [], []
    return ("pass" if row["passed"] else "fail"), row.get("detail", ""), [], ["build/can-vm/vm_checks.json",
                                                                              "build/can-vm/candump.log"]


def _fuzz(name, ev):
    runs = ev["fuzz"]
    if not isinstance(runs, list):
        return "fail", "no build/fuzz/fuzz.json (ci/fuzz did not run)", [], []
    row = next((r for r in runs if r["target"] == name), None)
    if row is None:
        return "missing", f"fuzz target '{name}' did not run in ci/fuzz", [], []
    ok = row["crashes"] == 0 and row["execs"] > 0
    return ("pass" if ok else "fail"), (f"{row['seconds']} s, {row['execs']} execs, corpus {row['corpus']}, "
                                        f"crashes {row['crashes']}"), [], ["build/fuzz/fuzz.json"]


def _pil(name, ev):
    """A ci/pil scenario (every family in both loop structures agrees with the host) or its hostile checks."""
    pil = ev.get("pil")
    if not isinstance(pil, dict) or "cases" not in pil:
        return "fail", "no build/pil/pil.json (ci/pil did not run)", [], []
    arts = ["build/pil/pil.json"]
    if name == "hostile":
        checks = pil.get("hostile_checks") or []
        bad = [c["check"] for c in checks if not c.get("ok")]
        if not checks:
            return "missing", "no hostile checks in pil.json", [], arts
        detail = f"{len(checks)} checks" + (f", failed: {', '.join(bad)}" if bad else "")
        return ("fail" if bad else "pass"), detail, [], arts
    cases = [c for c in pil["cases"] if c["scenario"] == name]
    if not cases:
        return "missing", f"ci/pil ran no case of '{name}'", [], arts
    bad = [f"{c['controller']} {c['loops']}" for c in cases if c.get("findings")]
    detail = (f"{len(cases) - len(bad)}/{len(cases)} family x loop structure pairs agree with the host "
              "(float32 and double)")
    return ("fail" if bad or len(cases) < 6 else "pass"), detail + (f"; differ: {', '.join(bad)}" if bad else ""), \
        [], arts


def _float32(name, ev):
    """ci/float32 (tests/float32/compare.py): the float32 build against the double build."""
    f = ev.get("float32")
    if not isinstance(f, dict) or "cases" not in f:
        return "fail", "no build/float32-compare/float32.json (ci/float32 did not run)", [], []
    arts = ["build/float32-compare/float32.json"]
    if name != "every_scenario":
        return "missing", f"ci/float32 has no check named '{name}'", [], arts
    per = {}
    for c in f.get("cases_run") or []:
        per.setdefault(c[0], set()).add((c[1], c[2]))
    short = sorted(s for s, pairs in per.items() if len(pairs) < 6)
    detail = (f"{f['cases'] - f['failed']}/{f['cases']} cases of {len(per)} scenarios take the same decisions "
              f"(largest {f['decision_diff_max_s'] * 1e3:.1f} ms) and peak within 2 LSB; measured: settling "
              f"{f['settling_within_1ms']}/{f['segments']} within 1 ms, release {f['release_within_1ms']}/"
              f"{f['release_decisions']} within 1 ms")
    if short:
        detail += f"; fewer than 6 family x loop pairs: {', '.join(short)}"
    checks = f.get("hostile_checks") or []
    bad = [c["check"] for c in checks if not c.get("ok")]
    detail += f"; hostile checks {len(checks) - len(bad)}/{len(checks)}"
    detail += f", failed: {', '.join(bad)}" if bad else ""
    return ("fail" if f["failed"] or short or not per or bad or not checks else "pass"), detail, [], arts


def _review(ref, ev):
    path, _, section = ref.partition(" ")
    if not os.path.exists(os.path.join(ev["root"], path)):
        return "missing", f"review document '{path}' does not exist", [], []
    if not section.strip():
        return "missing", f"review of '{path}' names no section", [], []
    return "review", f"analysis: {path}, {section.strip()}", [], [path]


CHECKERS = {"tests": _tests, "properties": _property, "modelcheck": _modelcheck, "integration": _integration,
            "fuzz": _fuzz, "pil": _pil, "float32": _float32, "review": _review}


def trace(ev):
    """Returns (rows, gaps): one row per requirement with its verifications; gaps name what is wrong."""
    rows, gaps = [], []
    goal_ids = {g["id"] for g in ev["concept"]["safety_goals"]}
    for r in ev["requirements"]:
        rid = r.get("id", "?")
        vb = r.get("verified_by") or {}
        vers = []
        for kind in KINDS:
            for name in vb.get(kind) or []:
                result, detail, cases, arts = CHECKERS[kind](name, ev)
                vers.append({"kind": kind, "name": name, "result": result, "detail": detail, "test_cases": cases,
                             "artefacts": arts})
                if result in ("missing", "fail"):
                    gaps.append(f"{rid}: {kind} '{name}': {result}: {detail}")
        if not vers:
            gaps.append(f"{rid}: no verification")
        if vers and all(v["result"] == "review" for v in vers):
            status = "reviewed"
        elif vers and all(v["result"] in ("pass", "review") for v in vers):
            status = "verified"
        else:
            status = "gap"
        for g in r.get("goals") or []:
            if g not in goal_ids:
                gaps.append(f"{rid}: goal '{g}' is not a safety goal of spec/safety_concept.md")
        if not r.get("goals"):
            gaps.append(f"{rid}: serves no safety goal")
        rows.append({"id": rid, "text": " ".join(str(r.get("text", "")).split()), "rationale": r.get("rationale", ""),
                     "goals": r.get("goals") or [], "status": status, "verifications": vers})
    return rows, gaps


def global_gaps(ev):
    """Gaps that are not one requirement's: coverage gate, surviving mutants, failed runs, missing artefacts."""
    gaps = []
    cov = ev["coverage"]
    if cov is None:
        gaps.append("coverage: no build/mcdc/report/coverage.json (ci/mcdc did not run)")
    else:
        for folder, (lmin, bmin) in COVERAGE_GATE.items():
            d = cov["folders"].get(folder)
            if d is None:
                gaps.append(f"coverage: {folder}/ not in the coverage summary")
                continue
            if d["line_pct"] is None or d["line_pct"] < lmin:
                gaps.append(f"coverage: {folder}/ lines {d['line_pct']} % < {lmin} %")
            if d["branch_pct"] is None or d["branch_pct"] < bmin:
                gaps.append(f"coverage: {folder}/ branches {d['branch_pct']} % < {bmin} %")
    mcdc = ev.get("mcdc")
    if not isinstance(mcdc, dict) or "groups" not in mcdc:
        gaps.append("mcdc: no build/mcdc/mcdc.json (ci/mcdc did not run)")
    else:
        for g in mcdc["groups"]:
            if not g.get("ok"):
                gaps.append(f"mcdc: {g['group']} {g['percent']} % < {g['minimum']} %")
        for p in mcdc.get("problems") or []:
            if "exception" in p:
                gaps.append(f"mcdc: {p}")
    pr = ev.get("prove")
    if not isinstance(pr, dict) or "alarms" not in pr:
        gaps.append("prove: no build/prove/prove.json (ci/prove did not run)")
    elif not pr.get("ok"):
        gaps.append(f"prove: the decision core's proofs: {'; '.join(pr.get('problems') or ['failed'])}")
    if isinstance(pr, dict) and not isinstance(pr.get("wp"), dict):
        gaps.append("prove: no WP results in build/prove/prove.json (ci/prove did not run WP)")
    mu = ev.get("mutation")
    if not isinstance(mu, dict) or "groups" not in mu:
        gaps.append("mutation: no build/mutation/mutation.json (ci/mutation did not run)")
    else:
        for g in mu["groups"].values():
            if not g.get("pass"):
                gaps.append(f"mutation: {g['name']} {g['score_pct']} % killed < {g['gate_pct']} %")
        for p in mu.get("problems") or []:
            if p.startswith("stale"):
                gaps.append(f"mutation: {p}")
    mc = ev["modelcheck"]
    if mc and "properties" in mc:
        for r in mc["properties"]:
            if not r.get("mutant_killed", False):
                gaps.append(f"modelcheck: mutant {r.get('mutant')} of '{r['property']}' survived")
            if r["result"] != "pass":
                gaps.append(f"modelcheck: '{r['property']}' {r['result']}")
    elif mc is None:
        gaps.append("modelcheck: no build/modelcheck/modelcheck.json")
    if isinstance(ev["fuzz"], list):
        for r in ev["fuzz"]:
            if r["crashes"]:
                gaps.append(f"fuzz: {r['target']} found {r['crashes']} crash(es)")
    for (preset, binary, name), r in sorted(ev["junit"].items()):
        if r["result"] != "pass":
            gaps.append(f"test: {preset} {binary} '{name}' {r['result']}")
    for preset in ("release", "asan"):
        if not any(k[0] == preset for k in ev["junit"]):
            gaps.append(f"test: no JUnit results from the {preset} build (build/{preset}/junit/; ci/test runs both)")
    for binary, cases in (ev["tags"] or {}).items():
        if cases is None:
            gaps.append(f"test binary {binary} is not built (build/release)")
    if ev["bench"] is None:
        gaps.append("bench: no runs.json from emb-bench compare")
    if ev["integration"] and not all(c["passed"] for c in ev["integration"].get("checks", [])):
        gaps.append("can-vm-test: a check failed")
    return gaps


def untraced_tags(ev):
    """Requirement-like tags carried by tests but named by no requirement (listed, not a gap)."""
    named = set()
    for r in ev["requirements"]:
        named |= set((r.get("verified_by") or {}).get("tests") or [])
    carried = set()
    for cases in (ev["tags"] or {}).values():
        for tags in (cases or {}).values():
            carried |= {t for t in tags if re.fullmatch(r"\[[A-Z]{2,5}-\d{3}\]", t)}
    return sorted(carried - named)
