#!/usr/bin/python3
"""Self-test of evidence/browser_check.py (ctest browser_check_self_test): a page whose image, inline
SVG and verdict are right passes; each single defect (a missing image, a console error, an uncaught
exception, a zero-size SVG, a verdict that contradicts the gate) fails with the problem that names it."""
import base64
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PNG = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWj"
                       "R9awAAAABJRU5ErkJggg==")
GOOD = ('<p id=verdict>PASS: all</p><img src="dot.png"><details><summary>s</summary>'
        '<svg width="40" height="20"><rect width="5" height="5"/></svg></details>')
DEFECTS = [  # name, body, expected problem text
    ("missing image", GOOD.replace("dot.png", "gone.png"), "image did not load: gone.png"),
    ("console error", GOOD + "<script>console.error('bad plot')</script>", "console error: bad plot"),
    ("uncaught exception", GOOD + "<script>noSuchFunction()</script>", "uncaught exception"),
    ("zero-size svg", GOOD.replace('width="40"', 'width="0"'), "inline svg #0 has no size"),
    ("wrong verdict", GOOD.replace("PASS: all", "FAIL: 2 gaps"), "the gate's verdict is PASS"),
]


def run(tmp, name, body):
    page = os.path.join(tmp, name.replace(" ", "_") + ".html")
    with open(page, "w") as f:
        f.write(f"<!doctype html><html><head><title>{name}</title></head><body>{body}</body></html>")
    p = subprocess.run([sys.executable, os.path.join(HERE, "browser_check.py"), page, "--verdict", "pass"],
                       capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout + p.stderr


def main():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        with open(os.path.join(tmp, "dot.png"), "wb") as f:
            f.write(PNG)
        rc, out = run(tmp, "good", GOOD)
        if rc != 0:
            failures.append(f"the good page fails (exit {rc}): {out}")
        for name, body, expect in DEFECTS:
            rc, out = run(tmp, name, body)
            if rc != 1 or expect not in out:
                failures.append(f"{name}: exit {rc}, expected 1 with '{expect}': {out}")
    for f in failures:
        print(f"browser check self-test: FAIL: {f}")
    print(f"browser check self-test: {1 + len(DEFECTS) - len(failures)}/{1 + len(DEFECTS)} cases right")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
