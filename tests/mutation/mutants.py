"""Mutant enumeration for ci/mutation (issue 16 item 3): every site of the mutation operators below in
the code (not comments, strings or preprocessor lines) of controller/ and supervisor/, in a stable
order, and a seeded sample of them.

Operators (the classic set of Offutt's "sufficient" operators, kept to one-token changes so that a
mutant is one reviewed line):
  ROR  relational:  < <=, <= <, > >=, >= >, == !=, != ==   (the boundary and the negated test)
  LCR  logical:     && ||, || &&
  AOR  arithmetic:  + -, - +, * /, / *
  CRP  constants:   integer n -> n + 1; non-zero floating x -> 1.1 x; true <-> false
  NEG  conditions:  !x -> x  (the negation dropped)
Binary operators are matched with the spaces clang-format puts around them, which keeps template
brackets, pointers and unary minus out. A mutant is identified by its file, the text of its line and
the n-th occurrence of the operator in that line, so that the reviewed equivalents
(tests/mutation/equivalent.yaml) survive edits elsewhere in the file.
"""
import hashlib
import os
import random
import re
import subprocess

CORE = ("supervisor/src/supervisor_core.c", "supervisor/src/monitors.cpp")
GROUPS = {"core": "decision core and monitors", "rest": "rest of controller/ and supervisor/"}
BINARY = {"<": "<=", "<=": "<", ">": ">=", ">=": ">", "==": "!=", "!=": "==",
          "&&": "||", "||": "&&", "+": "-", "-": "+", "*": "/", "/": "*"}
KIND = {"<": "ROR", "<=": "ROR", ">": "ROR", ">=": "ROR", "==": "ROR", "!=": "ROR",
        "&&": "LCR", "||": "LCR", "+": "AOR", "-": "AOR", "*": "AOR", "/": "AOR"}
BIN_RE = re.compile(r"(?<= )(<=|>=|==|!=|&&|\|\||<|>|\+|-|\*|/)(?= )")
NUM_RE = re.compile(r"(?<![\w.])(\d+\.\d*(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+|\d+)([uUlLfF]*)(?![\w.])")
BOOL_RE = re.compile(r"\b(true|false)\b")
NEG_RE = re.compile(r"(?<![\w)\]!])!(?!=)")


def group_of(path):
    return "core" if path in CORE else "rest"


def sources(root):
    out = subprocess.run(["git", "ls-files", "controller/src", "controller/include", "supervisor/src",
                          "supervisor/include"], cwd=root, capture_output=True, text=True, check=True).stdout
    return sorted(p for p in out.split() if p.endswith((".c", ".cpp", ".h", ".hpp")))


def code_mask(lines):
    """Per line, the text with comments, string and character literals blanked (same length), or
    None for a line the operators must not touch (preprocessor, static_assert, blank)."""
    masked, in_block = [], False
    for line in lines:
        out, i, n = [], 0, len(line)
        while i < n:
            if in_block:
                j = line.find("*/", i)
                if j < 0:
                    out.append(" " * (n - i))
                    i = n
                else:
                    out.append(" " * (j + 2 - i))
                    i, in_block = j + 2, False
                continue
            c = line[i]
            if line.startswith("//", i):
                out.append(" " * (n - i))
                break
            if line.startswith("/*", i):
                in_block = True
                out.append("  ")
                i += 2
                continue
            if c in "\"'":
                j = i + 1
                while j < n and line[j] != c:
                    j += 2 if line[j] == "\\" else 1
                out.append(" " * (min(j + 1, n) - i))
                i = j + 1
                continue
            out.append(c)
            i += 1
        text = "".join(out)
        stripped = text.strip()
        if not stripped or stripped.startswith("#") or "static_assert" in text or "typedef char" in text:
            masked.append(None)
        else:
            masked.append(text)
    return masked


def _float_repl(lit):
    v = float(lit)
    if v == 0.0:
        return None
    r = f"{v * 1.1:.6g}"
    return r if ("." in r or "e" in r) else r + ".0"


def enumerate_mutants(root):
    """Every mutant of every source file, in file and line order."""
    out = []
    for path in sources(root):
        with open(os.path.join(root, path)) as f:
            out += mutants_of(path, f.read())
    return out


def mutants_of(path, text):
    """The mutants of one file's text, in line order."""
    out = []
    lines = text.split("\n")
    copies = {}  # a line text seen n times before in this file: its mutants' keys carry n
    for ln, code in enumerate(code_mask(lines), start=1):
        if code is None:
            continue
        orig = lines[ln - 1]
        copy = copies.get(orig.strip(), 0)
        copies[orig.strip()] = copy + 1
        sites = []
        for m in BIN_RE.finditer(code):
            sites.append((m.start(), m.end(), KIND[m.group(1)], m.group(1), BINARY[m.group(1)]))
        for m in NUM_RE.finditer(code):
            lit, suffix = m.group(1), m.group(2)
            if "." in lit or "e" in lit.lower() or "f" in suffix.lower():
                repl = _float_repl(lit)
            else:
                repl = str(int(lit) + 1)
            if repl is not None:
                sites.append((m.start(1), m.end(1), "CRP", lit, repl))
        for m in BOOL_RE.finditer(code):
            sites.append((m.start(), m.end(), "CRP", m.group(1), "false" if m.group(1) == "true" else "true"))
        for m in NEG_RE.finditer(code):
            sites.append((m.start(), m.end(), "NEG", "!", ""))
        seen = {}
        for start, end, kind, frm, to in sorted(sites):
            nth = seen.get((kind, frm), 0)
            seen[(kind, frm)] = nth + 1
            mutated = orig[:start] + to + orig[end:]
            key = f"{path}|{orig.strip()}|{copy}|{frm}->{to}|{nth}"
            out.append({"id": hashlib.sha1(key.encode()).hexdigest()[:10], "file": path, "line": ln,
                        "kind": kind, "from": frm, "to": to, "nth": nth, "copy": copy, "group": group_of(path),
                        "original": orig.strip(), "mutated": mutated.strip(), "_mutated_line": mutated})
    return out


def sample(mutants, seed, per_group):
    """A seeded sample of per_group[g] mutants from each group g (all of them when None), in
    enumeration order. The same seed and source give the same sample on every machine."""
    rng = random.Random(seed)
    chosen = []
    for g in sorted(GROUPS):
        pool = [m for m in mutants if m["group"] == g]
        n = per_group.get(g)
        chosen += pool if n is None or n >= len(pool) else rng.sample(pool, n)
    order = {m["id"]: i for i, m in enumerate(mutants)}
    return sorted(chosen, key=lambda m: order[m["id"]])
