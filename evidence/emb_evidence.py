#!/usr/bin/python3
"""emb-evidence: turns the artefacts of one commit's runs into the safety-case evidence bundle
under build/evidence/ (evidence.json, traceability.csv, safety_case.yaml + .svg, index.html) and
gates on it: exit 1 with the list of gaps when a requirement has no verification, names one that
does not exist or did not pass, coverage is below its gate, or a mutant survived model checking.
Exit 2 on bad arguments or an unusable input file. Schema: evidence/SCHEMA.md.

Usage: emb_evidence.py [--build DIR] [--out DIR] [--report DIR]. Needs Debian's /usr/bin/python3
with python3-yaml, and graphviz's dot."""
import argparse
import csv
import datetime
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import collect  # noqa: E402
import confidence  # noqa: E402
import gsn  # noqa: E402
import traceability as trace  # noqa: E402
import report_html  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCHEMA = "emb-guard-evidence/1"


def gather(build_root, report_dir):
    ev = {"schema": SCHEMA, "root": ROOT,
          "generated_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")}
    ev["requirements"] = collect.requirements(ROOT)
    ev["concept"] = collect.safety_concept(ROOT)
    ev["tags"] = collect.test_tags(os.path.join(build_root, "release"))
    ev["junit"] = collect.junit(build_root, ev["tags"])
    ev["properties"] = collect.properties(ev["junit"], ev["tags"])
    ev["modelcheck"] = collect.load_json(os.path.join(build_root, "modelcheck", "modelcheck.json"))
    ev["fuzz"] = collect.load_json(os.path.join(build_root, "fuzz", "fuzz.json"))
    ev["integration"] = collect.load_json(os.path.join(build_root, "can-vm", "vm_checks.json"))
    ev["coverage"] = collect.coverage(build_root, set(trace.COVERAGE_GATE))
    ev["bench"] = collect.bench(report_dir)
    ev["campaign"] = collect.campaign(build_root)
    ev["pil"] = collect.pil(build_root)
    ev["float32"] = collect.float32(build_root)
    ev["mcdc"] = collect.mcdc(build_root)
    ev["prove"] = collect.prove(build_root)
    ev["mutation"] = collect.mutation(build_root)
    ev["defeaters"] = confidence.load_defeaters(ROOT)
    ev["provenance"] = collect.provenance(ROOT, build_root)
    ev["untraced_tags"] = trace.untraced_tags(ev)
    for key in ("modelcheck", "fuzz", "integration"):
        if isinstance(ev[key], dict) and "_error" in ev[key]:
            raise ValueError(ev[key]["_error"])
    return ev


def bundle_json(ev, rows, gaps, gsn_tree, gsn_status):
    """The machine-readable bundle (evidence/SCHEMA.md); JUnit keyed as preset/binary/case."""
    tests = []
    for binary, cases in (ev["tags"] or {}).items():
        for name, tags in sorted((cases or {}).items()):
            res = {p: ev["junit"].get((p, binary, name)) for p in collect.JUNIT_PRESETS}
            tests.append({"binary": binary, "name": name, "tags": tags,
                          "results": {p: ({"result": r["result"], "time_s": r["time_s"], "junit": r["file"]}
                                          if r else None) for p, r in res.items()}})
    bench = None
    if ev["bench"]:
        keep = ("scenario", "controller", "loops", "param_set", "final_state", "faults", "segments", "fault_checks")
        bench = {"runs_json": os.path.relpath(ev["bench"]["runs_json"], ROOT), "seed": ev["bench"]["data"].get("seed"),
                 "bounds": ev["bench"]["data"].get("bounds"),
                 "runs": [{k: r.get(k) for k in keep if k in r} for r in ev["bench"]["data"].get("runs", [])]}
    return {"schema": SCHEMA, "generated_utc": ev["generated_utc"], "passed": not gaps, "gaps": gaps,
            "provenance": ev["provenance"], "hazards": ev["concept"]["hazards"],
            "safety_goals": ev["concept"]["safety_goals"], "requirements": rows, "tests": tests,
            "untraced_tags": ev["untraced_tags"], "properties": ev["properties"], "modelcheck": ev["modelcheck"],
            "fuzz": ev["fuzz"], "coverage": {"gate": {k: {"line_pct": v[0], "branch_pct": v[1]}
                                                      for k, v in trace.COVERAGE_GATE.items()},
                                             "summary": ev["coverage"]},
            "integration": ev["integration"], "bench": bench, "campaign": ev["campaign"], "pil": ev.get("pil"),
            "float32": ev.get("float32"), "mcdc": ev.get("mcdc"), "prove": ev.get("prove"),
            "mutation": ev.get("mutation"), "defeaters": ev.get("defeaters"),
            "gsn": {"file": "safety_case.yaml", "picture": "safety_case.svg",
                    "red": sorted(k for k, s in gsn_status.items() if s == "gap"),
                    "undeveloped": sorted(k for k, s in gsn_tree.items() if s.get("undeveloped")),
                    "residual_risks": sorted(k for k, s in gsn_status.items() if s == "residual")}}


def write_csv(path, rows):
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["requirement", "goals", "status", "kind", "verification", "result", "detail", "artefacts"])
        for r in rows:
            for v in r["verifications"] or [{"kind": "", "name": "", "result": "missing", "detail": "no verification",
                                             "artefacts": []}]:
                w.writerow([r["id"], " ".join(r["goals"]), r["status"], v["kind"], v["name"], v["result"],
                            v["detail"], " ".join(v["artefacts"])])
    os.replace(path + ".tmp", path)


def main(argv):
    ap = argparse.ArgumentParser(prog="emb-evidence", description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build root (default build/)")
    ap.add_argument("--out", default=None, help="output directory (default <build>/evidence)")
    ap.add_argument("--report", default=None, help="emb-bench compare output (default <out>/bench)")
    try:
        a = ap.parse_args(argv)
    except SystemExit as ex:
        return 2 if ex.code else 0
    out = a.out or os.path.join(a.build, "evidence")
    report_dir = a.report or os.path.join(out, "bench")
    if not os.path.isdir(a.build):
        print(f"emb-evidence: build directory '{a.build}' does not exist", file=sys.stderr)
        return 2
    os.makedirs(out, exist_ok=True)
    try:
        ev = gather(a.build, report_dir)
    except (ValueError, OSError) as ex:
        print(f"emb-evidence: unusable input: {ex}", file=sys.stderr)
        return 2
    rows, gaps = trace.trace(ev)
    gaps += trace.global_gaps(ev)
    tree, status, gsn_gaps = gsn.build(ev, rows, trace.COVERAGE_GATE)
    gaps += gsn_gaps
    with open(os.path.join(out, "safety_case.yaml"), "w") as f:
        f.write(gsn.to_yaml(tree))
    dot = gsn.to_dot(tree, status)
    with open(os.path.join(out, "safety_case.dot"), "w") as f:
        f.write(dot)
    svgs = []
    for name, text in (("safety_case.svg", dot), ("safety_case_overview.svg", gsn.to_dot(tree, status, False))):
        ok, err = gsn.render_svg(text, os.path.join(out, name))
        if not ok:
            gaps.append(f"gsn: graphviz could not render {name}: {err}")
            svgs.append("<p class=fail>no picture: graphviz failed</p>")
        else:
            t = open(os.path.join(out, name)).read()
            svgs.append(t[t.find("<svg"):])
    svg = svgs
    write_csv(os.path.join(out, "traceability.csv"), rows)
    doc = bundle_json(ev, rows, gaps, tree, status)
    with open(os.path.join(out, "evidence.json.tmp"), "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(os.path.join(out, "evidence.json.tmp"), os.path.join(out, "evidence.json"))
    report_html.write(os.path.join(out, "index.html"), ev, rows, gaps, svg, trace.COVERAGE_GATE, report_dir)
    n = len(rows)
    ver = sum(1 for r in rows if r["status"] != "gap")
    print(f"emb-evidence: {n} requirements, {ver} verified, {n - ver} with gaps; "
          f"{len(doc['tests'])} test cases, {len(ev['properties'])} property runs; bundle in {os.path.relpath(out)}/")
    if gaps:
        print(f"emb-evidence: FAILED, {len(gaps)} gap(s):")
        for g in gaps:
            print(f"  {g}")
        return 1
    print("emb-evidence: passed: every requirement verified, coverage and mutant gates met")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
