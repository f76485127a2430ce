"""Collectors for the evidence bundle: each reads one artefact of a run and returns plain data.
No judgement here (trace.py decides what passed); a missing artefact is reported as None or an
empty list with the path that was looked for, never guessed. Debian python3 + python3-yaml."""
import glob
import hashlib
import json
import os
import re
import subprocess
import xml.etree.ElementTree as ET

import yaml

# The Catch2 test binaries of the Release build, and the build trees whose JUnit XML counts.
TEST_BINARIES = ["tests/emb_unit_tests", "tests/emb_fuzzy_oracle_tests", "tests/emb_no_alloc_tests",
                 "property_tests/emb_property_tests"]
JUNIT_PRESETS = ["release", "asan"]


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def load_json(path):
    if not os.path.exists(path):
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        return {"_error": f"{path}: {e}"}


def requirements(root):
    with open(os.path.join(root, "spec", "requirements.yaml")) as f:
        return yaml.safe_load(f).get("requirements") or []


def _md_table_rows(text, first_cell_re):
    rows = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells and re.fullmatch(first_cell_re, cells[0]):
            rows.append(cells)
    return rows


def safety_concept(root):
    """Hazards (section 1) and safety goals (section 2) from spec/safety_concept.md's tables."""
    text = open(os.path.join(root, "spec", "safety_concept.md")).read()
    hazards = [{"id": c[0], "hazard": c[1], "worst_case": c[2] if len(c) > 2 else ""}
               for c in _md_table_rows(text, r"H\d+")]
    goals = [{"id": c[0], "against": re.findall(r"H\d+", c[1]), "statement": c[2], "ftti": c[3] if len(c) > 3 else ""}
             for c in _md_table_rows(text, r"SG\d+")]
    assumptions = ""
    m = re.search(r"^## 6\. (.*?)$", text, re.M)
    if m:
        assumptions = m.group(1)
    return {"hazards": hazards, "safety_goals": goals, "assumptions_section": assumptions}


def test_tags(build):
    """For every compiled Catch2 binary: test case name -> its tags, from the binary itself."""
    out = {}
    for rel in TEST_BINARIES:
        exe = os.path.join(build, rel)
        name = os.path.basename(rel)
        if not os.access(exe, os.X_OK):
            out[name] = None
            continue
        listing = subprocess.run([exe, "--list-tags"], stdout=subprocess.PIPE, text=True).stdout
        tags = re.findall(r"^\s+\d+\s+(\[[^\]]+\])\s*$", listing, re.M)
        names = subprocess.run([exe, "--list-test-names-only"], stdout=subprocess.PIPE, text=True).stdout
        cases = {n: [] for n in names.splitlines() if n.strip()}
        for tag in tags:
            lst = subprocess.run([exe, "--list-test-names-only", tag], stdout=subprocess.PIPE, text=True).stdout
            for n in lst.splitlines():
                if n in cases:
                    cases[n].append(tag)
        out[name] = cases
    return out


def junit(build_root, tags):
    """All Catch2 JUnit results: {(preset, binary, case name) -> {...}}, each section folded into the
    compiled test case it belongs to (a JUnit name is "case" or "case/section/..."; case names may
    themselves contain "/", so the longest known case that prefixes the name wins)."""
    results = {}
    for preset in JUNIT_PRESETS:
        for path in sorted(glob.glob(os.path.join(build_root, preset, "junit", "*.xml"))):
            try:
                tree = ET.parse(path)
            except ET.ParseError as e:
                results[(preset, "?", os.path.basename(path))] = {"result": "error", "detail": f"unreadable: {e}",
                                                                  "file": path, "time_s": 0.0, "out": "", "err": ""}
                continue
            for suite in tree.iter("testsuite"):
                binary = suite.get("name", "?")
                known = sorted((tags.get(binary) or {}).keys(), key=len, reverse=True)
                for tc in suite.iter("testcase"):
                    full = tc.get("name", "")
                    case = next((k for k in known if full == k or full.startswith(k + "/")), full)
                    key = (preset, binary, case)
                    r = results.setdefault(key, {"result": "pass", "time_s": 0.0,
                                                 "file": os.path.relpath(path, build_root),
                                                 "out": "", "err": "", "detail": ""})
                    if full == case:
                        r["time_s"] = float(tc.get("time", 0.0) or 0.0)
                    bad = tc.find("failure") if tc.find("failure") is not None else tc.find("error")
                    if bad is not None:
                        r["result"] = "fail"
                        r["detail"] = (bad.get("message") or "") + " " + (bad.text or "").strip()[:400]
                    for tag, k in (("system-out", "out"), ("system-err", "err")):
                        el = tc.find(tag)
                        if el is not None and el.text:
                            r[k] += el.text
    return results


def properties(junit_results, tags):
    """RapidCheck properties: the test cases tagged [property], with cases run and seed from their output."""
    props = []
    cases = (tags.get("emb_property_tests") or {})
    for name, tg in sorted(cases.items()):
        if "[property]" not in tg:
            continue
        for preset in JUNIT_PRESETS:
            r = junit_results.get((preset, "emb_property_tests", name))
            entry = {"name": name, "preset": preset, "tags": tg, "result": "not run", "cases": None, "seed": None,
                     "statement": None, "junit": None}
            if r:
                text = r["out"] + r["err"] + r["detail"]
                m = re.search(r"OK, passed (\d+) tests", text)
                f = re.search(r"Falsifiable after (\d+) tests", text)
                s = re.search(r"seed=(\d+)", text)
                # RapidCheck prints "OK, passed N tests" only for a property with a distribution;
                # otherwise success means max_success cases passed, as configured.
                mx = re.search(r"max_success=(\d+)", text)
                st = re.search(r"^- (.+)$", r["out"], re.M)
                entry.update(result=r["result"], junit=r["file"], seed=int(s.group(1)) if s else None,
                             statement=st.group(1) if st else None,
                             cases=int(m.group(1)) if m else (
                                 int(f.group(1)) if f else
                                 (int(mx.group(1)) if mx and r["result"] == "pass" else None)))
                if f:
                    entry["result"] = "fail"
                    rep = re.search(r'reproduce: "([^"]+)"|RC_PARAMS="reproduce=([^"]+)"', text)
                    entry["falsified"] = text[text.find("Falsifiable"):][:600]
                    entry["reproduce"] = (rep.group(1) or rep.group(2)) if rep else None
            props.append(entry)
    return props


def coverage(build_root, folders):
    """Per top-level folder line and branch coverage from llvm-cov's JSON export of the mcdc build (ci/mcdc:
    clang source-based coverage of every test). It replaced gcovr's figures (ci/coverage, still there to run
    by hand) in ci/test: the same tests, counted once, 11 minutes less."""
    export = load_json(os.path.join(build_root, "mcdc", "report", "coverage.json"))
    try:
        files = export["data"][0]["files"]
    except (TypeError, KeyError, IndexError):
        return None
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    per = {}
    for f in files:
        top = os.path.relpath(f["filename"], root).split("/")[0]
        d = per.setdefault(top, {"line_total": 0, "line_covered": 0, "branch_total": 0, "branch_covered": 0})
        s = f["summary"]
        d["line_total"] += int(s["lines"]["count"])
        d["line_covered"] += int(s["lines"]["covered"])
        d["branch_total"] += int(s["branches"]["count"])
        d["branch_covered"] += int(s["branches"]["covered"])
    for top, d in per.items():
        d["line_pct"] = round(100.0 * d["line_covered"] / d["line_total"], 1) if d["line_total"] else None
        d["branch_pct"] = round(100.0 * d["branch_covered"] / d["branch_total"], 1) if d["branch_total"] else None
        d["gated"] = top in folders
    totals = export["data"][0].get("totals", {})
    return {"tool": "llvm-cov 19 (ci/mcdc)", "folders": dict(sorted(per.items())),
            "total": {"line_percent": totals.get("lines", {}).get("percent"),
                      "branch_percent": totals.get("branches", {}).get("percent"),
                      "function_percent": totals.get("functions", {}).get("percent")}}


def bench(report_dir):
    runs = load_json(os.path.join(report_dir, "runs.json"))
    if runs is None:
        return None
    pngs = glob.glob(os.path.join(report_dir, "**", "*.png"), recursive=True)
    plots = sorted(os.path.relpath(p, report_dir) for p in pngs)
    return {"runs_json": os.path.join(report_dir, "runs.json"), "data": runs, "plots": plots}


def campaign(build_root):
    """The comparison campaign ci/test ran (emb-bench campaign): its claims over all cases, sets and cost."""
    c = load_json(os.path.join(build_root, "campaign", "campaign.json"))
    if not isinstance(c, dict) or "claims" not in c:
        return None
    return {"campaign_json": os.path.join("build", "campaign", "campaign.json"), "param_set": c.get("param_set"),
            "seed": c.get("seed"), "sets": c.get("sets"), "cost": c.get("cost"),
            "claims": [cl for cl in c["claims"] if cl.get("group") == "all"], "per_law": c.get("per_law")}


def pil(build_root):
    """The processor-in-the-loop runs of ci/pil (target/pil/run.py): cases, checks, sizes, instruction counts."""
    d = load_json(os.path.join(build_root, "pil", "pil.json"))
    if not isinstance(d, dict) or "cases" not in d:
        return None
    return {"pil_json": os.path.join("build", "pil", "pil.json"), "ok": d.get("ok"), "cases": d["cases"],
            "hostile_checks": d.get("hostile_checks"), "node_image_sizes": d.get("node_image_sizes"),
            "sizes": d.get("sizes"), "instructions": d.get("instructions")}


def prove(build_root):
    """Frama-C EVA over the decision core from ci/prove (spec/prove/eva_gate.py)."""
    d = load_json(os.path.join(build_root, "prove", "prove.json"))
    return d if isinstance(d, dict) and "alarms" in d else None


def mutation(build_root):
    """The mutation score from ci/mutation (tests/mutation/run.py): per group, and every mutant's verdict."""
    d = load_json(os.path.join(build_root, "mutation", "mutation.json"))
    return d if isinstance(d, dict) and "groups" in d else None


def mcdc(build_root):
    """MC/DC per group and file from ci/mcdc (tests/mcdc/gate.py): clang 19's -fcoverage-mcdc."""
    d = load_json(os.path.join(build_root, "mcdc", "mcdc.json"))
    if not isinstance(d, dict) or "groups" not in d:
        return None
    return {"mcdc_json": os.path.join("build", "mcdc", "mcdc.json"), "ok": d.get("ok"), "groups": d["groups"],
            "files": d.get("files"), "uncovered": d.get("uncovered"), "problems": d.get("problems")}


def float32(build_root):
    """The float32-vs-double comparison of ci/float32 (tests/float32/compare.py): the summary, every
    case run, and the findings of the cases that failed (the per-case measurements stay in the file)."""
    d = load_json(os.path.join(build_root, "float32-compare", "float32.json"))
    if not isinstance(d, dict) or "rows" not in d:
        return None
    out = {k: v for k, v in d.items() if k != "rows"}
    out["float32_json"] = os.path.join("build", "float32-compare", "float32.json")
    out["cases_run"] = [r["case"] for r in d["rows"]]
    out["failed_cases"] = [{"case": r["case"], "findings": r["findings"]} for r in d["rows"] if r.get("findings")]
    return out


def _version(cmd):
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=20)
        return p.stdout.strip().splitlines()[0] if p.stdout.strip() else None
    except (OSError, subprocess.TimeoutExpired):
        return None


DEB_PACKAGES = ["catch2", "librapidcheck-dev", "libfuzzylite-dev", "libeigen3-dev", "nlohmann-json3-dev",
                "libcli11-dev", "libfmt-dev", "libbenchmark-dev", "spin", "gcovr", "graphviz", "clang",
                "libclang-rt-14-dev", "qemu-system-x86", "busybox-static", "can-utils", "python3-yaml",
                "python3-matplotlib", "gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "qemu-system-arm"]


def provenance(root, build_root):
    def git(*a):
        return subprocess.run(["git", "-C", root, *a], stdout=subprocess.PIPE, text=True).stdout.strip()
    dirty = [line for line in git("status", "--porcelain", "--untracked-files=no").splitlines() if line.strip()]
    tools = {"g++": _version(["g++", "--version"]), "clang++": _version(["clang++", "--version"]),
             "cmake": _version(["cmake", "--version"]), "spin": _version(["spin", "-V"]),
             "gcovr": _version(["gcovr", "--version"]), "dot": _version(["dot", "-V"]),
             "qemu": _version(["qemu-system-x86_64", "--version"]),
             "qemu-system-arm": _version(["qemu-system-arm", "--version"]),
             "arm-none-eabi-gcc": _version(["arm-none-eabi-gcc", "--version"]),
             "python3": _version(["/usr/bin/python3", "--version"])}
    pkgs = {}
    for p in DEB_PACKAGES:
        v = subprocess.run(["dpkg-query", "-W", "-f=${Version}", p], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, text=True).stdout.strip()
        pkgs[p] = v or None
    binaries = []
    # Executables of the Release, ASan and fuzz builds (CMake's own probes excluded), and the VM's
    # kernel and initramfs that ci/can-vm-test booted.
    executables = [p for pattern in ("release/**/*", "asan/**/*", "fuzz/fuzz/fuzz_*")
                   for p in glob.glob(os.path.join(build_root, pattern), recursive=True)
                   if os.path.isfile(p) and os.access(p, os.X_OK) and "/CMakeFiles/" not in p
                   and not p.endswith((".sh", ".py"))]
    vm = glob.glob(os.path.join(build_root, "can-vm", "kernel-*", "root", "boot", "vmlinuz-*")) + \
        glob.glob(os.path.join(build_root, "can-vm", "initramfs.cpio.gz"))
    firmware = glob.glob(os.path.join(build_root, "cortex-m4", "target", "*.elf"))
    for p in sorted(executables + vm + firmware):
        binaries.append({"path": os.path.relpath(p, root), "sha256": sha256(p), "bytes": os.path.getsize(p)})
    inputs = []
    for rel in git("ls-files").splitlines():
        p = os.path.join(root, rel)
        if os.path.isfile(p):
            inputs.append({"path": rel, "sha256": sha256(p)})
    return {"commit": git("rev-parse", "HEAD"), "branch": git("rev-parse", "--abbrev-ref", "HEAD"),
            "dirty": bool(dirty), "dirty_files": [line[3:] for line in dirty], "tools": tools, "debian_packages": pkgs,
            "binaries": binaries, "inputs": inputs}
