#!/usr/bin/python3
"""Self-test of the mutant enumeration (ctest mutation_enumeration): comments, strings, character
literals, preprocessor lines and static_asserts are never mutated; each operator gives the
replacement its table says; ids are stable against edits elsewhere in the file and distinct for
repeated lines; the seeded sample is reproducible and stratified by group."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mutants as mu  # noqa: E402

SRC = """#include <x.h>  // a < b
static_assert(kN > 1, "n");
int f(int a, int b) {  /* a + b
   still a comment: a && b */
  const char* s = "a < b";
  if (a < b && !ready) return a * 2;  // c > d
  return b == 'x' ? 0.5f : 1;
}
int g(int a, int b) { return a - b; }
int h(int a, int b) { return a - b; }
"""


def main():
    failures = []
    ms = mu.mutants_of("controller/src/x.cpp", SRC)
    got = sorted((m["line"], m["kind"], m["from"], m["to"]) for m in ms)
    want = sorted([(6, "ROR", "<", "<="), (6, "LCR", "&&", "||"), (6, "NEG", "!", ""), (6, "AOR", "*", "/"),
                   (6, "CRP", "2", "3"), (7, "ROR", "==", "!="), (7, "CRP", "0.5", "0.55"), (7, "CRP", "1", "2"),
                   (9, "AOR", "-", "+"), (10, "AOR", "-", "+")])
    if got != want:
        failures.append(f"sites: got {got}, want {want}")
    m6 = [m for m in ms if m["line"] == 6 and m["kind"] == "ROR"][0]
    if m6["mutated"] != "if (a <= b && !ready) return a * 2;  // c > d":
        failures.append(f"mutated line: {m6['mutated']}")
    ids = [m["id"] for m in ms]
    if len(set(ids)) != len(ids):
        failures.append("two mutants share an id (the repeated line g/h must differ)")
    shifted = mu.mutants_of("controller/src/x.cpp", "// a new first line\n" + SRC)
    if sorted(m["id"] for m in shifted) != sorted(ids):
        failures.append("ids moved with a line inserted above")
    if any(m["group"] != "rest" for m in ms) or mu.group_of("supervisor/src/supervisor_core.c") != "core":
        failures.append("groups")
    pool = ms + mu.mutants_of("supervisor/src/monitors.cpp", SRC)
    a = mu.sample(pool, 7, {"core": 3, "rest": 4})
    b = mu.sample(pool, 7, {"core": 3, "rest": 4})
    if [m["id"] for m in a] != [m["id"] for m in b]:
        failures.append("the same seed gave two samples")
    if sum(m["group"] == "core" for m in a) != 3 or sum(m["group"] == "rest" for m in a) != 4:
        failures.append("the sample is not 3 core + 4 rest")
    if [m["id"] for m in mu.sample(pool, 8, {"core": 3, "rest": 4})] == [m["id"] for m in a]:
        failures.append("another seed gave the same sample")
    for f in failures:
        print(f"mutation enumeration self-test: FAIL: {f}")
    verdict = "passed" if not failures else "FAILED"
    print(f"mutation enumeration self-test: {verdict} ({len(ms)} mutants of the sample file)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
