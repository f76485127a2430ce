#!/usr/bin/python3
"""Self-test of the evidence gate (ctest evidence_gate): a synthetic run in which everything passes
must give no gap, and each single defect must give exactly the gap that names its requirement or
gate. Exit 1 on the first wrong answer. Standard library + python3-yaml (through trace)."""
import copy
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gsn  # noqa: E402
import traceability as trace  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def healthy():
    def req(rid, **vb):
        return {"id": rid, "text": "t", "rationale": "r", "goals": ["SG1"], "verified_by": vb}
    return {
        "root": ROOT,
        "concept": {"hazards": [{"id": "H1", "hazard": "h", "worst_case": "w"}],
                    "safety_goals": [{"id": "SG1", "against": ["H1"], "statement": "s", "ftti": "1 ms"}]},
        "requirements": [req("SUP-001", tests=["[SUP-001]"]), req("SUP-002", properties=["prop a"]),
                         req("SUP-003", modelcheck=["p1"]), req("CAN-001", integration=["chk"]),
                         req("CAN-002", fuzz=["tgt"]), req("SUP-004", review=["spec/safety_concept.md section 5"]),
                         req("TGT-001", pil=["step15k", "hostile"]), req("TGT-002", float32=["every_scenario"])],
        "tags": {"emb_unit_tests": {"case one": ["[SUP-001]"]},
                 "emb_property_tests": {"prop a": ["[property]", "[SUP-002]"]}},
        "junit": {("release", "emb_unit_tests", "case one"): {"result": "pass", "file": "junit/u.xml", "time_s": 0.1},
                  ("asan", "emb_unit_tests", "case one"): {"result": "pass", "file": "junit/u.xml", "time_s": 0.2}},
        "properties": [{"name": "prop a", "preset": "release", "tags": ["[property]"], "result": "pass", "cases": 200,
                        "seed": 1, "junit": "junit/p.xml"}],
        "modelcheck": {"properties": [{"property": "p1", "kind": "safety", "result": "pass", "exhaustive": True,
                                       "mutant": 1, "mutant_killed": True, "states_stored": 10, "depth_reached": 3,
                                       "witness": {"premise": "x", "reachable": True, "trail_steps": 5}}]},
        "prove": {"alarms": 0, "ok": True, "problems": [],
                  "wp": {"goals": 10, "proved": 10, "ok": True, "problems": [],
                         "contracts": [{"function": "f", "ensures": "e", "goals": 2, "proved": True}]}},
        "integration": {"checks": [{"check": "chk", "passed": True, "detail": "d"}]},
        "fuzz": [{"target": "tgt", "seconds": 30, "execs": 1000, "corpus": 5, "crashes": 0}],
        "coverage": {"folders": {"controller": {"line_pct": 99.0, "branch_pct": 90.0},
                                 "supervisor": {"line_pct": 99.0, "branch_pct": 90.0}}},
        "bench": {"data": {}},
        "pil": {"cases": [{"scenario": "step15k", "controller": f, "loops": lo, "findings": []}
                          for f in ("pid", "fuzzy-pid", "vuf-pid") for lo in ("multi", "single")],
                "hostile_checks": [{"check": "missing firmware", "ok": True}]},
        "float32": {"cases": 12, "failed": 0, "decision_diff_max_s": 0.0, "settling_within_1ms": 3, "segments": 3,
                    "release_within_1ms": 0, "release_decisions": 0,
                    "cases_run": [[s, f, lo] for s in ("step15k", "clearance") for f in ("pid", "fuzzy-pid", "vuf-pid")
                                  for lo in ("multi", "single")],
                    "hostile_checks": [{"check": "beyond float", "ok": True}]},
        "mcdc": {"groups": [{"group": "decision core and monitors", "conditions": 10, "covered": 10, "excepted": 0,
                             "percent": 100.0, "minimum": 100.0, "ok": True}], "problems": [], "ok": True},
        "mutation": {"seed": 16, "sampled": 4, "population": 100, "pass": True, "problems": [],
                     "groups": {g: {"name": n, "gate_pct": gate, "score_pct": 100.0, "pass": True, "killed": 2,
                                    "survived": 0, "equivalent": 0, "stillborn": 0}
                                for g, n, gate in (("core", "decision core and monitors", 90.0),
                                                   ("rest", "rest of controller/ and supervisor/", 80.0))}},
        "defeaters": [{"id": "D1", "challenges": "Sn_mutation", "doubt": "a sample", "residual_risk": "stated"},
                      {"id": "D2", "challenges": "G_conf_mcdc", "doubt": "host build", "resolution": "PIL"}],
    }


def gaps_of(ev):
    """The gaps ci/evidence reports: traceability, global gates, and the GSN's (defeaters, undeveloped)."""
    rows, gaps = trace.trace(ev)
    ev.setdefault("provenance", {"commit": "0" * 40, "dirty": False})
    _, _, gsn_gaps = gsn.build(ev, rows, trace.COVERAGE_GATE)
    return rows, gaps + trace.global_gaps(ev) + gsn_gaps


def main():
    failures = []
    rows, gaps = gaps_of(healthy())
    if gaps:
        failures.append(f"healthy run has gaps: {gaps}")
    if {r["id"]: r["status"] for r in rows}.get("SUP-004") != "reviewed":
        failures.append("a review-only requirement is not listed as reviewed")

    tried = []

    def defect(name, mutate, must_name):
        tried.append(name)
        ev = copy.deepcopy(healthy())
        mutate(ev)
        _, g = gaps_of(ev)
        if not any(must_name in x for x in g):
            failures.append(f"{name}: no gap naming '{must_name}' (gaps: {g})")

    defect("tag removed from its test", lambda ev: ev["tags"]["emb_unit_tests"].update({"case one": []}), "SUP-001")
    defect("test failed under ASan",
           lambda ev: ev["junit"][("asan", "emb_unit_tests", "case one")].update(result="fail"), "SUP-001")
    defect("test did not run", lambda ev: ev.update(junit={}), "SUP-001")
    defect("property broken", lambda ev: ev["properties"][0].update(result="fail", cases=17), "SUP-002")
    defect("property not run", lambda ev: ev["properties"][0].update(result="not run"), "SUP-002")
    defect("model-check property failed", lambda ev: ev["modelcheck"]["properties"][0].update(result="fail"), "SUP-003")
    defect("mutant survived", lambda ev: ev["modelcheck"]["properties"][0].update(mutant_killed=False),
           "mutant 1 of 'p1' survived")
    defect("search not exhaustive", lambda ev: ev["modelcheck"]["properties"][0].update(exhaustive=False), "SUP-003")
    defect("model check did not run", lambda ev: ev.update(modelcheck=None), "SUP-003")
    defect("integration check failed", lambda ev: ev["integration"]["checks"][0].update(passed=False), "CAN-001")
    defect("fuzz crash", lambda ev: ev["fuzz"][0].update(crashes=1), "CAN-002")
    defect("fuzz target missing", lambda ev: ev.update(fuzz=[]), "CAN-002")
    defect("review without a section",
           lambda ev: ev["requirements"][5]["verified_by"].update(review=["spec/safety_concept.md"]), "SUP-004")
    defect("review of a missing document",
           lambda ev: ev["requirements"][5]["verified_by"].update(review=["spec/nothing.md section 1"]), "SUP-004")
    defect("no verification", lambda ev: ev["requirements"][0].update(verified_by={}), "SUP-001: no verification")
    defect("unknown goal", lambda ev: ev["requirements"][0].update(goals=["SG9"]), "SUP-001: goal 'SG9'")
    defect("coverage below", lambda ev: ev["coverage"]["folders"]["supervisor"].update(branch_pct=84.9),
           "supervisor/ branches 84.9")
    defect("coverage missing", lambda ev: ev.update(coverage=None), "coverage: no")
    defect("PIL pair differs", lambda ev: ev["pil"]["cases"][3].update(findings=["peak force"]), "TGT-001")
    defect("PIL family missing", lambda ev: ev["pil"]["cases"].pop(), "TGT-001")
    defect("PIL hostile check failed", lambda ev: ev["pil"]["hostile_checks"][0].update(ok=False), "TGT-001")
    defect("PIL did not run", lambda ev: ev.update(pil=None), "TGT-001")
    defect("float32 case failed", lambda ev: ev["float32"].update(failed=1), "TGT-002")
    defect("float32 pair missing", lambda ev: ev["float32"]["cases_run"].pop(), "TGT-002")
    defect("float32 hostile check failed", lambda ev: ev["float32"]["hostile_checks"][0].update(ok=False), "TGT-002")
    defect("float32 did not run", lambda ev: ev.update(float32=None), "TGT-002")
    defect("MC/DC below its gate", lambda ev: ev["mcdc"]["groups"][0].update(ok=False, percent=95.0), "mcdc: decision")
    defect("MC/DC did not run", lambda ev: ev.update(mcdc=None), "mcdc: no")
    defect("vacuous model-check property",
           lambda ev: ev["modelcheck"]["properties"][0]["witness"].update(reachable=False), "SUP-003")
    defect("EVA alarm", lambda ev: ev["prove"].update(alarms=1, ok=False, problems=["1 alarm(s)"]),
           "prove: the decision core's proofs: 1 alarm")
    defect("EVA did not run", lambda ev: ev.update(prove=None), "prove: no")
    defect("WP did not run", lambda ev: ev["prove"].pop("wp"), "prove: no WP")
    defect("WP goal not proved", lambda ev: (ev["prove"]["wp"].update(proved=9, ok=False),
                                             ev["prove"].update(ok=False, problems=["WP: 1 of 10 goals not proved"])),
           "prove: the decision core's proofs: WP")
    defect("float32 check unknown",
           lambda ev: ev["requirements"][7]["verified_by"].update(float32=["some"]), "TGT-002")
    defect("mutation score below its gate",
           lambda ev: ev["mutation"]["groups"]["core"].update({"pass": False, "score_pct": 85.0}),
           "mutation: decision core and monitors 85.0 %")
    defect("mutation did not run", lambda ev: ev.update(mutation=None), "mutation: no")
    defect("stale equivalent mutant", lambda ev: ev["mutation"]["problems"].append("stale equivalent (no such mutant "
                                                                                   "in the source): x.cpp: a < b"),
           "mutation: stale equivalent")
    defect("defeater with neither resolution nor residual risk",
           lambda ev: ev["defeaters"][0].pop("residual_risk"), "defeater D1: needs exactly one")
    defect("defeater with both", lambda ev: ev["defeaters"][1].update(residual_risk="also"),
           "defeater D2: needs exactly one")
    defect("defeater of a missing element", lambda ev: ev["defeaters"][0].update(challenges="G_gone"),
           "defeater D1: challenges 'G_gone'")
    # The confidence branch's solutions are green on a healthy run (a red one would colour G0 red while
    # the gate passes), and the witness solution turns red on a vacuous property.
    ev = copy.deepcopy(healthy())
    ev["modelcheck"]["properties"].append({"property": "ends", "kind": "endstates", "result": "pass",
                                           "exhaustive": True, "mutant_killed": True})
    rows, _ = gaps_of(ev)
    _, status, _ = gsn.build(ev, rows, trace.COVERAGE_GATE)
    red = sorted(k for k, v in status.items() if v == "gap")
    if red:
        failures.append(f"healthy run has red GSN elements: {red}")
    ev["modelcheck"]["properties"][0]["witness"]["reachable"] = False
    if gsn.build(ev, rows, trace.COVERAGE_GATE)[1].get("Sn_witness") != "gap":
        failures.append("a vacuous property leaves Sn_witness green")
    defect("undeveloped goal", lambda ev: ev["concept"]["safety_goals"].append(
        {"id": "SG2", "against": ["H1"], "statement": "s2", "ftti": "1 s"}), "gsn: 1 undeveloped goal(s): G_SG2")
    if failures:
        print("evidence gate self-test: FAILED\n  " + "\n  ".join(failures))
        return 1
    print(f"evidence gate self-test: healthy run passes; {len(tried)} single defects each give the gap that names them")
    return 0


if __name__ == "__main__":
    sys.exit(main())
