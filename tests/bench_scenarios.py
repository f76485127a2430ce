"""The built-in scenario names of an emb-bench build, as it lists them when asked for one that does
not exist (one definition for tests/float32/compare.py and tests/throughput/golden.py)."""
import subprocess
import sys


def builtin_scenarios(bench, who):
    """Every built-in name of `bench`; exits naming `who` when the build does not list them."""
    p = subprocess.run([bench, "run", "--scenario", "?"], capture_output=True, text=True)
    text = p.stderr + p.stdout
    start = text.find("(built-in: ")
    if start < 0:
        sys.exit(f"{who}: {bench} did not list its scenarios:\n{text}")
    return text[start + len("(built-in: "):text.index(")", start)].split(", ")
