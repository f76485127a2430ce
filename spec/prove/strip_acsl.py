#!/usr/bin/python3
"""Blanks the ACSL annotations (/*@ ... */ and //@ ...) of a C file, keeping every line break, so
that EVA analyses the same code on the same lines without assuming the contracts (ci/prove).
Usage: strip_acsl.py IN OUT"""
import re
import sys


def strip(text):
    """The text with each annotation's characters replaced by spaces, its line breaks kept."""
    def blank(m):
        return re.sub(r"[^\n]", " ", m.group(0))
    # Annotations only: a /*@ inside a string or an ordinary comment does not occur in the core.
    text = re.sub(r"/\*@.*?\*/", blank, text, flags=re.S)
    return re.sub(r"//@[^\n]*", blank, text)


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        src = open(sys.argv[1]).read()
    except OSError as e:
        print(f"strip_acsl: {e}", file=sys.stderr)
        return 2
    out = strip(src)
    if out.count("\n") != src.count("\n") or "/*@" in out or "//@" in out:
        print("strip_acsl: an annotation is left or a line was lost", file=sys.stderr)
        return 1
    with open(sys.argv[2], "w") as f:
        f.write(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
