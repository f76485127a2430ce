#!/usr/bin/python3
"""Mutation testing (issue 16 item 3): applies a seeded sample of mutants (tests/mutation/mutants.py)
of controller/ and supervisor/ to a copy of the tree, one at a time, rebuilds the test programs and runs
the tests that guard that code: the unit tests and the property tests (Catch2 --abort: the first failing
test kills the mutant); a surviving mutant of supervisor_core.c also goes through ci/prove: Frama-C EVA
(3 s: an out-of-bounds write that no release-build test sees is an alarm there) and WP on the ACSL
contracts (about 150 s). With --modelcheck
such a survivor is also model-checked (spec/modelcheck.py --no-mutants on the copy, about 6 minutes).

Outcomes: killed (a test failed, crashed or ran past the time limit), survived, equivalent (survived and
listed with its reason in tests/mutation/equivalent.yaml), stillborn (did not compile: not counted).
Score per group = killed / (killed + survived). Gate: >= 90 % on the decision core and monitors,
>= 80 % on the rest; an equivalent entry that matches no mutant of the source (stale) is an error.
Writes build/mutation/mutation.json and prints every survivor with its line before and after.

Usage: run.py [--core N] [--rest N] [--all] [--seed S] [--modelcheck] [--out DIR] [--only ID,...]
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import yaml

import mutants as mu

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GATE = {"core": 90.0, "rest": 80.0}
TARGETS = ["emb_unit_tests", "emb_property_tests", "emb-node"]
TESTS = ["tests/emb_unit_tests", "property_tests/emb_property_tests"]
# Test specs per program: the [TOOL-002] cases (campaign shards merged against the serial run, a
# resumed shard, tune with 1 and N threads) compare the bench with itself and cannot tell a mutated
# controller or supervisor from the original; they took 26 s of every mutant's run (2026-12-19).
# The [vehicle] cases (issue 20) test the vehicle model, which no controller or supervisor code reaches;
# the [estimator] and [EST-005] cases (issue 19, ~10 s a run) test the estimator beside the node, which
# does not act on it yet: they would only slow every mutant down. "~[.]": a spec of exclusions alone
# would also select the hidden exploration cases ([.explore-*]).
SPECS = {"tests/emb_unit_tests": ["~[.]~[TOOL-002]~[vehicle]~[estimator]"],
         "property_tests/emb_property_tests": ["~[.]~[EST-005]"]}


def sync_copy(src_root, copy):
    """The tracked and untracked-but-not-ignored files of the tree, copied where they differ (an
    unchanged file is not touched, so the copy's build stays incremental between runs)."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=src_root, capture_output=True,
                           text=True, check=True).stdout.split("\n")
    for rel in filter(None, files):
        s, d = os.path.join(src_root, rel), os.path.join(copy, rel)
        if not os.path.isfile(s):
            continue
        with open(s, "rb") as f:
            data = f.read()
        if os.path.isfile(d):
            with open(d, "rb") as f:
                if f.read() == data:
                    continue
        os.makedirs(os.path.dirname(d), exist_ok=True)
        # A fresh time stamp (not copy2's): a file restored over a killed run's mutant must be newer
        # than the mutant's object file, or the build keeps the mutant.
        shutil.copy(s, d)


def build(copy, log):
    bdir = os.path.join(copy, "build")
    if not os.path.isfile(os.path.join(bdir, "CMakeCache.txt")):
        subprocess.run(["cmake", "-S", copy, "-B", bdir, "-DCMAKE_BUILD_TYPE=Release", "-DEMB_BUILD_PERF=OFF",
                        "-DEMB_WERROR=OFF"], stdout=log, stderr=log, check=True)
    r = subprocess.run(["cmake", "--build", bdir, "-j2", "--target", *TARGETS], stdout=log, stderr=log,
                       timeout=1200)
    return r.returncode == 0


def run_tests(copy, timeout_s):
    """Both test programs at once (2 cores); the first failure stops the other. Returns (verdict, detail)."""
    bdir = os.path.join(copy, "build")
    # A fixed RapidCheck seed (RapidCheck's default 100 cases): with a fresh seed per run a mutant's
    # verdict changed from one run to the next (fuzzy_pid.cpp:28 killed in one, survived in another).
    env = dict(os.environ, RC_PARAMS="max_success=100 seed=20261212")
    procs = [subprocess.Popen([os.path.join(bdir, t), *SPECS[t], "--abort", "--reporter", "compact"], cwd=bdir, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for t in TESTS]
    t0, verdict, detail = time.monotonic(), "survived", ""
    while any(p.poll() is None for p in procs):
        failed = [p for p in procs if p.poll() not in (None, 0)]
        if failed or time.monotonic() - t0 > timeout_s:
            break
        time.sleep(0.05)
    for p, t in zip(procs, TESTS):
        if p.poll() is None:
            p.kill()
            if verdict == "survived" and time.monotonic() - t0 > timeout_s:
                verdict, detail = "killed", f"timeout after {timeout_s:.0f} s ({t})"
        out = p.communicate()[0]
        if p.returncode not in (0, None) and p.returncode != -9 and verdict == "survived":
            lines = [ln for ln in out.splitlines() if "failed" in ln.lower()]
            first = lines[0][:200] if lines else f"exit {p.returncode}"
            verdict, detail = "killed", f"{os.path.basename(t)}: {first}"
    return verdict, detail, time.monotonic() - t0


def eva(copy, log):
    """The copy's own ci/prove (Frama-C EVA over the decision core, 3 s, then WP on its contracts,
    about 150 s): an out-of-bounds index or a wrapping counter that no release-build test can see is
    an EVA alarm there, a broken latch, priority or range an unproved WP goal. Run as a script, it cds into
    the copy first, which also sets $PWD (Frama-C resolves relative paths against $PWD, not the cwd)."""
    r = subprocess.run(["bash", os.path.join(copy, "ci", "prove")], cwd=copy, stdout=log, stderr=log, timeout=600)
    return r.returncode == 0


def modelcheck(copy, log):
    r = subprocess.run(["/usr/bin/python3", os.path.join(copy, "spec", "modelcheck.py"), "--no-mutants",
                        "--build-dir", os.path.join(copy, "build", "modelcheck")], stdout=log, stderr=log,
                       timeout=1800)
    return r.returncode == 0


def load_equivalents(path):
    with open(path) as f:
        entries = (yaml.safe_load(f) or {}).get("equivalent") or []
    for e in entries:
        missing = [k for k in ("file", "original", "mutated", "reason") if not str(e.get(k, "")).strip()]
        if missing:
            raise ValueError(f"{path}: an entry lacks {', '.join(missing)}: {e}")
    return entries


def main():
    # SIGTERM runs the finally clauses too (the mutated file of the copy is restored); a run killed
    # harder is repaired by the next one, whose sync_copy rewrites every file that differs.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--core", type=int, default=8, help="mutants sampled from the decision core and monitors")
    ap.add_argument("--rest", type=int, default=8, help="mutants sampled from the rest")
    ap.add_argument("--all", action="store_true", help="every mutant (hours)")
    ap.add_argument("--headers", action="store_true",
                    help="sample the headers' mutants too (each rebuilds most of the tree: about 3 min here)")
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--only", default="", help="comma-separated mutant ids (after sampling: none sampled)")
    ap.add_argument("--modelcheck", action="store_true", help="SPIN on the core's surviving mutants")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "mutation"))
    ap.add_argument("--equivalent", default=os.path.join(ROOT, "tests", "mutation", "equivalent.yaml"))
    a = ap.parse_args()
    try:
        equivalents = load_equivalents(a.equivalent)
    except (OSError, ValueError, yaml.YAMLError) as e:
        print(f"mutation: {e}", file=sys.stderr)
        return 2
    everything = mu.enumerate_mutants(ROOT)
    problems = []
    index = {}  # a line repeated in a file gives one mutant per copy: an entry covers them all
    for m in everything:
        index.setdefault((m["file"], m["original"], m["mutated"]), []).append(m)
    equiv_ids = {}
    for e in equivalents:
        ms = index.get((e["file"], e["original"].strip(), e["mutated"].strip()))
        if not ms:
            problems.append(f"stale equivalent (no such mutant in the source): {e['file']}: {e['original']}")
        for m in ms or []:
            equiv_ids[m["id"]] = e["reason"].strip()
    if a.only:
        ids = set(a.only.split(","))
        chosen = [m for m in everything if m["id"] in ids]
    else:
        pool = everything if a.all or a.headers else [m for m in everything if not m["file"].endswith((".h", ".hpp"))]
        chosen = mu.sample(pool, a.seed, {} if a.all else {"core": a.core, "rest": a.rest})
    os.makedirs(a.out, exist_ok=True)
    copy = os.path.join(a.out, "src")
    t_start = time.monotonic()
    with open(os.path.join(a.out, "build.log"), "w") as log:
        sync_copy(ROOT, copy)
        if not build(copy, log):
            print("mutation: the unmutated copy does not build (build/mutation/build.log)", file=sys.stderr)
            return 1
        verdict, detail, base_s = run_tests(copy, 1800)
        if verdict != "survived":
            print(f"mutation: the unmutated tests fail: {detail}", file=sys.stderr)
            return 1
        timeout_s = 2.0 * base_s + 30.0
        print(f"mutation: {len(chosen)} of {len(everything)} mutants (seed {a.seed}); unmutated tests {base_s:.0f} s, "
              f"time limit {timeout_s:.0f} s", flush=True)
        results = []
        for i, m in enumerate(chosen, 1):
            path = os.path.join(copy, m["file"])
            with open(path) as f:
                original = f.read()
            lines = original.split("\n")
            assert lines[m["line"] - 1].strip() == m["original"], m
            lines[m["line"] - 1] = m["_mutated_line"]
            t0 = time.monotonic()
            try:
                with open(path, "w") as f:
                    f.write("\n".join(lines))
                if not build(copy, log):
                    verdict, detail = "stillborn", "does not compile"
                else:
                    verdict, detail, _ = run_tests(copy, timeout_s)
                    # The decision core's own checks: Frama-C EVA and WP always, SPIN on request (SPIN
                    # runs supervisor_core.c; monitors.cpp is not in the model). A reviewed equivalent
                    # mutant skips them (WP alone is 150 s; the review's reason is in equivalent.yaml).
                    if verdict == "survived" and m["id"] in equiv_ids:
                        pass
                    elif verdict == "survived" and m["file"] == mu.CORE[0] and not eva(copy, log):
                        verdict, detail = "killed", "ci/prove: Frama-C EVA alarm or unproved WP goal"
                    if (verdict == "survived" and m["id"] not in equiv_ids and a.modelcheck and m["file"] == mu.CORE[0]
                            and not modelcheck(copy, log)):
                        verdict, detail = "killed", "spec/modelcheck.py: a property fails"
            finally:
                with open(path, "w") as f:
                    f.write(original)
            if verdict == "survived" and m["id"] in equiv_ids:
                verdict, detail = "equivalent", equiv_ids[m["id"]]
            r = {k: v for k, v in m.items() if not k.startswith("_")}
            r.update(verdict=verdict, detail=detail, seconds=round(time.monotonic() - t0, 1))
            results.append(r)
            print(f"mutation: [{i}/{len(chosen)}] {verdict:10s} {m['id']} {m['file']}:{m['line']} {m['kind']} "
                  f"{m['from']} -> {m['to'] or '(dropped)'} ({r['seconds']} s)", flush=True)
        build(copy, log)  # leave the copy's build unmutated
    groups = {}
    for g in mu.GROUPS:
        rs = [r for r in results if r["group"] == g]
        count = {v: sum(1 for r in rs if r["verdict"] == v) for v in ("killed", "survived", "equivalent", "stillborn")}
        scored = count["killed"] + count["survived"]
        pct = round(100.0 * count["killed"] / scored, 1) if scored else None
        ok = (pct is not None and pct >= GATE[g]) or (scored == 0 and bool(a.only))  # --only: a group may be empty
        if not ok:
            problems.append(f"{mu.GROUPS[g]}: {pct} % killed of {scored} non-equivalent mutants < {GATE[g]} %")
        groups[g] = {"name": mu.GROUPS[g], "gate_pct": GATE[g], "score_pct": pct, "pass": ok,
                     "population": sum(1 for m in everything if m["group"] == g), **count}
    report = {"seed": a.seed, "sampled": len(chosen), "population": len(everything), "modelcheck": a.modelcheck,
              "all": a.all, "headers": a.all or a.headers, "seconds": round(time.monotonic() - t_start),
              "groups": groups,
              "problems": problems, "pass": not problems, "mutants": results}
    with open(os.path.join(a.out, "mutation.json"), "w") as f:
        json.dump(report, f, indent=1)
    for r in results:
        if r["verdict"] == "survived":
            print(f"mutation: SURVIVED {r['id']} {r['file']}:{r['line']}\n    - {r['original']}\n    + {r['mutated']}")
    for g in groups.values():
        print(f"mutation: {g['name']}: {g['killed']} killed, {g['survived']} survived, {g['equivalent']} equivalent, "
              f"{g['stillborn']} stillborn: {g['score_pct']} % (gate {g['gate_pct']} %)")
    for p in problems:
        print(f"mutation: FAIL: {p}")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
