#!/usr/bin/python3
"""MC/DC gate (issue 16 item 1): reads llvm-cov's JSON export of the mcdc build and the reviewed
exceptions (tests/mcdc/exceptions.yaml), and checks per group:
  - the decision core and the monitors (supervisor_core.c, monitors.cpp): 100 % of conditions
    shown to independently affect their decision, or listed as an exception with its reason;
  - controller/ and the rest of supervisor/ (sources and headers): >= 90 %.
Exceptions are for the 100 % group only. An exception that names no uncovered condition (stale:
the code moved or a test now covers it) is an error too, so the list cannot silently outgrow the code.
Writes build/mcdc/mcdc.json (per file, per group, every uncovered condition with its source text)
and prints the uncovered conditions. Exit 1 when a gate is missed or an exception is stale.
Usage: gate.py EXPORT.json [--exceptions FILE] [--out FILE]
"""
import argparse
import json
import os
import sys

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORE = ("supervisor/src/supervisor_core.c", "supervisor/src/monitors.cpp")
GROUPS = [  # name, files (prefix match unless listed), minimum %
    ("decision core and monitors", lambda f: f in CORE, 100.0),
    ("controller/", lambda f: f.startswith("controller/"), 90.0),
    ("rest of supervisor/", lambda f: f.startswith("supervisor/") and f not in CORE, 90.0),
]


def source_line(path, line):
    try:
        with open(os.path.join(ROOT, path)) as f:
            return f.read().splitlines()[line - 1].strip()
    except (OSError, IndexError):
        return "?"


def uncovered(files):
    """(file, decision line, condition index 1-based) of every condition without an independence
    pair. A decision instantiated more than once (a header, a template) counts as covered when any
    instantiation covers the condition, as llvm-cov's summary does for lines."""
    seen = {}
    for f in files:
        for rec in f.get("mcdc_records", []):
            key = (f["rel"], rec[0], rec[1])
            conds = rec[-1]
            prev = seen.get(key)
            seen[key] = conds if prev is None else [a or b for a, b in zip(prev, conds)]
    out = []
    for (path, line, col), conds in sorted(seen.items()):
        for i, ok in enumerate(conds):
            if not ok:
                out.append({"file": path, "line": line, "column": col, "condition": i + 1})
    return seen, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("export")
    ap.add_argument("--exceptions", default=os.path.join(ROOT, "tests", "mcdc", "exceptions.yaml"))
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "mcdc", "mcdc.json"))
    a = ap.parse_args()
    try:
        with open(a.export) as f:
            data = json.load(f)["data"][0]["files"]
        with open(a.exceptions) as f:
            exceptions = (yaml.safe_load(f) or {}).get("exceptions") or []
    except (OSError, ValueError, KeyError, IndexError, yaml.YAMLError) as e:
        print(f"mcdc gate: {e}", file=sys.stderr)
        return 2
    files = []
    for f in data:
        rel = os.path.relpath(f["filename"], ROOT)
        if rel.startswith(("controller/", "supervisor/")):
            f["rel"] = rel
            files.append(f)
    seen, missing = uncovered(files)
    problems = []
    excepted = set()
    for ex in exceptions:
        key = (ex.get("file"), ex.get("line"), ex.get("condition"))
        if not ex.get("reason"):
            problems.append(f"exception {key}: no reason")
        if ex.get("file") not in CORE:
            problems.append(f"exception {key}: only the decision core and the monitors take exceptions (the 90 % "
                            "gates leave room for what a test cannot reach)")
        hit = [m for m in missing if (m["file"], m["line"], m["condition"]) == key]
        if not hit:
            problems.append(f"stale exception {key}: no such uncovered condition (moved, or now covered)")
        excepted |= {key}
    per_file = {}
    for (path, line, col), conds in seen.items():
        r = per_file.setdefault(path, {"conditions": 0, "covered": 0, "excepted": 0})
        r["conditions"] += len(conds)
        r["covered"] += sum(1 for c in conds if c)
        r["excepted"] += sum(1 for i, c in enumerate(conds) if not c and (path, line, i + 1) in excepted)
    for m in missing:
        m["source"] = source_line(m["file"], m["line"])
        m["excepted"] = (m["file"], m["line"], m["condition"]) in excepted
    groups = []
    for name, member, minimum in GROUPS:
        rows = [r for p, r in per_file.items() if member(p)]
        n = sum(r["conditions"] for r in rows)
        cov = sum(r["covered"] for r in rows)
        exc = sum(r["excepted"] for r in rows)
        pct = 100.0 * (cov + exc) / n if n else 100.0
        groups.append({"group": name, "conditions": n, "covered": cov, "excepted": exc, "percent": round(pct, 2),
                       "minimum": minimum, "ok": pct >= minimum and n > 0})
        if not groups[-1]["ok"]:
            problems.append(f"{name}: MC/DC {pct:.1f} % ({cov} covered + {exc} excepted of {n}) < {minimum} %")
    result = {"groups": groups, "files": per_file, "uncovered": missing, "problems": problems, "ok": not problems}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)
    for m in missing:
        tag = "excepted" if m["excepted"] else "UNCOVERED"
        print(f"mcdc: {tag:9s} {m['file']}:{m['line']} C{m['condition']}: {m['source'][:110]}")
    for p, r in sorted(per_file.items()):
        print(f"mcdc: {p:48s} {r['covered']:3d}/{r['conditions']:3d} conditions" +
              (f" (+{r['excepted']} excepted)" if r["excepted"] else ""))
    for g in groups:
        verdict = "ok" if g["ok"] else "BELOW"
        print(f"mcdc: {g['group']:28s} {g['percent']:6.2f} % (gate {g['minimum']:.0f} %): {verdict}")
    for p in problems:
        print(f"mcdc: {p}")
    print(f"mcdc: {'gate met' if not problems else 'FAILED'}; written {os.path.relpath(a.out, ROOT)}")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
