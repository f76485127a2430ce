#!/usr/bin/python3
"""Checks spec/requirements.yaml (or the file given as the only argument): every requirement has text,
rationale and at least one verification; every model-check property it names is an ltl block in
spec/supervisor.pml (or the two checks ci/modelcheck adds); every test tag is carried by a test in
tests/ or property_tests/; every review names an existing file and a section; every goal is a safety goal of
spec/safety_concept.md; every ci/can-vm-test check, ci/pil scenario and fuzz target named exists. Exit 1 with the
list of problems. Needs python3-yaml."""
import os
import re
import sys

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "spec", "requirements.yaml")
    with open(path) as f:
        doc = yaml.safe_load(f)
    reqs = doc.get("requirements") if isinstance(doc, dict) else None
    if not isinstance(reqs, list) or not reqs:
        print("spec/requirements.yaml: no 'requirements' list")
        return 1
    pml = open(os.path.join(ROOT, "spec", "supervisor.pml")).read()
    properties = set(re.findall(r"^ltl (\w+)", pml, re.M)) | {"valid_end_states", "all_states_reachable"}
    sources = ""
    for d in ("tests", "property_tests"):
        base = os.path.join(ROOT, d)
        if os.path.isdir(base):
            for name in sorted(os.listdir(base)):
                if name.endswith(".cpp"):
                    sources += open(os.path.join(base, name)).read()
    tags_in_tests = set(re.findall(r'TEST_CASE\("[^"]*",\s*"([^"]*)"', sources))
    test_names = set(re.findall(r'TEST_CASE\("([^"]*)"', sources))
    carried = set()
    for t in tags_in_tests:
        carried |= set(re.findall(r"\[[^\]]+\]", t))
    vm_src = open(os.path.join(ROOT, "can", "vm", "vm_checks.py")).read()
    m = re.search(r"^CHECKS = \[(.*?)\]", vm_src, re.M | re.S)
    vm_checks = set(re.findall(r'"(\w+)"', m.group(1))) if m else set()
    pil_src = open(os.path.join(ROOT, "target", "pil", "run.py")).read()
    m = re.search(r"^SCENARIOS = \[(.*?)\]", pil_src, re.M | re.S)
    pil_cases = (set(re.findall(r'"(\w+)"', m.group(1))) if m else set()) | {"hostile"}
    concept = open(os.path.join(ROOT, "spec", "safety_concept.md")).read()
    safety_goals = set(re.findall(r"^\| (SG\d+) \|", concept, re.M))
    problems, seen = [], set()
    # ctest's catch_discover_tests splits a test name at ';' (a CMake list): such a test never runs
    # under ctest (found by ci/evidence, which saw no JUnit result for three of them).
    for n in sorted(test_names):
        if ";" in n:
            problems.append(f"test case '{n}': a ';' in its name splits it under ctest; it would never run")
    for r in reqs:
        rid = r.get("id", "?")
        if not re.fullmatch(r"[A-Z]{2,5}-\d{3}", str(rid)):
            problems.append(f"{rid}: id must look like SUP-001")
        if rid in seen:
            problems.append(f"{rid}: duplicate id")
        seen.add(rid)
        for key in ("text", "rationale"):
            if not r.get(key):
                problems.append(f"{rid}: missing {key}")
        goals = r.get("goals")
        if not isinstance(goals, list) or not goals:
            problems.append(f"{rid}: no safety goal (goals: [SG1, ...])")
        for g in goals or []:
            if g not in safety_goals:
                problems.append(f"{rid}: goal '{g}' is not a safety goal of spec/safety_concept.md")
        v = r.get("verified_by") or {}
        if not any(v.get(k) for k in ("modelcheck", "tests", "properties", "review", "integration", "fuzz", "pil",
                                      "float32")):
            problems.append(f"{rid}: no verification")
        for p in v.get("modelcheck") or []:
            if p not in properties:
                problems.append(f"{rid}: model-check property '{p}' is not in spec/supervisor.pml")
        for t in v.get("tests") or []:
            if t not in carried:
                problems.append(f"{rid}: no test carries the tag {t}")
        for prop in v.get("properties") or []:
            if prop not in test_names:
                problems.append(f"{rid}: no property test named '{prop}'")
        for c in v.get("integration") or []:
            if c not in vm_checks:
                problems.append(f"{rid}: no ci/can-vm-test check named '{c}'")
        for c in v.get("pil") or []:
            if c not in pil_cases:
                problems.append(f"{rid}: no ci/pil scenario or check named '{c}' (target/pil/run.py, 'hostile')")
        for c in v.get("float32") or []:
            if c != "every_scenario":
                problems.append(f"{rid}: ci/float32 has one check, 'every_scenario', not '{c}'")
        for t in v.get("fuzz") or []:
            if not os.path.exists(os.path.join(ROOT, "fuzz", f"fuzz_{t}.cpp")):
                problems.append(f"{rid}: no fuzz target fuzz/fuzz_{t}.cpp")
        for doc_ref in v.get("review") or []:
            path, _, section = doc_ref.partition(" ")
            if not os.path.exists(os.path.join(ROOT, path)):
                problems.append(f"{rid}: review document '{path}' does not exist")
            if not section.strip():
                problems.append(f"{rid}: review '{doc_ref}' names no section of {path}")
    if problems:
        print("spec/check_requirements: FAILED\n  " + "\n  ".join(problems))
        return 1
    print(f"spec/check_requirements: {len(reqs)} requirements, each with an existing verification")
    return 0


if __name__ == "__main__":
    sys.exit(main())
