#!/usr/bin/python3
"""A property-test campaign in blocks, shardable (issue 18 item 1).

The campaign is B blocks of C RapidCheck cases each; block b runs every property with
RC_PARAMS="max_success=C seed=S+b". Shard K of N runs the blocks b with b % N == K, so each shard is
reproducible alone and the merge of all N shards equals the serial run (timing aside).

  campaign.py run --blocks B --cases C --seed S [--shard K/N] [--filter F] --out FILE [--binary PATH]
  campaign.py merge SHARD.json... --out FILE

A merged (or serial) result lists per property the blocks that passed and, for each failure, the
block's reproduce string and RapidCheck's message; exit status 1 when a property failed. Errors in
the arguments or the shard files: one line naming the problem, exit 2.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_BINARY = os.path.join(ROOT, "build", "release", "property_tests", "emb_property_tests")


class UsageError(Exception):
    pass


def parse_shard(text):
    try:
        k, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise UsageError(f"--shard: expected K/N (e.g. 0/4), got '{text}'")
    if n < 1 or not 0 <= k < n:
        raise UsageError(f"--shard: K/N needs N >= 1 and 0 <= K < N, got '{text}'")
    return k, n


def run_block(binary, seed, cases, test_filter):
    """Every property (or those the filter selects) with one seed: {test name: result}."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "junit.xml")
        cmd = [binary, "--reporter", "junit", "--out", out]
        if test_filter:
            cmd.insert(1, test_filter)
        env = dict(os.environ, RC_PARAMS=f"max_success={cases} seed={seed}")
        proc = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if not os.path.exists(out):
            raise RuntimeError(f"{binary} wrote no report (exit {proc.returncode}): {proc.stderr.strip()[:300]}")
        results = {}
        for tc in ET.parse(out).getroot().iter("testcase"):
            name = tc.get("name").split("/")[0]
            fail = tc.find("failure")
            if fail is None:
                fail = tc.find("error")
            entry = results.setdefault(name, {"passed": True})
            if fail is not None:
                entry["passed"] = False
                entry["message"] = ((fail.get("message") or "") + "\n" + (fail.text or "")).strip()[:4000]
        if not results:
            raise RuntimeError(f"no property matched the filter '{test_filter}'")
        return results


def identity(args, k, n):
    return {"kind": "property_shard", "seed": args.seed, "cases": args.cases, "blocks": args.blocks,
            "filter": args.filter or "", "shard": {"index": k, "count": n}}


def cmd_run(args):
    k, n = parse_shard(args.shard)
    if args.blocks < 1 or args.cases < 1:
        raise UsageError("--blocks and --cases must be >= 1")
    if not os.access(args.binary, os.X_OK):
        raise UsageError(f"--binary: {args.binary} is not executable (build the release preset)")
    t0 = time.monotonic()
    blocks = {}
    mine = list(range(k, args.blocks, n))
    for i, b in enumerate(mine):
        blocks[str(b)] = run_block(args.binary, args.seed + b, args.cases, args.filter)
        rate = (i + 1) / max(time.monotonic() - t0, 1e-9)
        print(f"properties: block {b} done ({i + 1}/{len(mine)} of shard {k}/{n}, {rate:.2f} blocks/s, "
              f"ETA {(len(mine) - i - 1) / rate:.0f} s)", file=sys.stderr)
    shard = identity(args, k, n)
    shard["results"] = blocks
    shard["cost"] = {"wall_s": time.monotonic() - t0}
    write_json(args.out, shard if n > 1 else summarise([shard]))
    return 0


def summarise(shards):
    first = shards[0]
    blocks = {}
    for s in shards:
        blocks.update(s["results"])
    props = {}
    for b in sorted(blocks, key=int):
        for name, r in sorted(blocks[b].items()):
            p = props.setdefault(name, {"blocks_passed": 0, "cases_asked": 0, "failures": []})
            p["cases_asked"] += first["cases"]
            if r["passed"]:
                p["blocks_passed"] += 1
            else:
                p["failures"].append({"block": int(b), "reproduce":
                                      f"RC_PARAMS=\"max_success={first['cases']} seed={first['seed'] + int(b)}\"",
                                      "message": r.get("message", "")})
    return {"kind": "property_campaign", "seed": first["seed"], "cases": first["cases"],
            "blocks": first["blocks"], "filter": first["filter"], "properties": props,
            "failed": sorted(n for n, p in props.items() if p["failures"]),
            "cost": {"wall_s": sum(s["cost"]["wall_s"] for s in shards), "shards": len(shards)}}


def cmd_merge(args):
    shards = []
    for path in args.shards:
        try:
            with open(path) as f:
                shards.append(json.load(f))
        except (OSError, ValueError) as e:
            raise UsageError(f"{path}: cannot read a property shard ({e})")
    for s in shards:
        if not isinstance(s, dict) or s.get("kind") != "property_shard":
            raise UsageError("a file is not a property shard (\"kind\": \"property_shard\" missing)")
        for key in ("seed", "cases", "blocks", "filter"):
            if s.get(key) != shards[0].get(key):
                raise UsageError(f"the shards disagree on \"{key}\" (not one campaign)")
        if s["shard"]["count"] != shards[0]["shard"]["count"]:
            raise UsageError("the shards disagree on the shard count")
    n = shards[0]["shard"]["count"]
    seen = [s["shard"]["index"] for s in shards]
    for k in range(n):
        if seen.count(k) == 0:
            raise UsageError(f"shard {k}/{n} is missing (re-run it alone: --shard {k}/{n})")
        if seen.count(k) > 1:
            raise UsageError(f"shard {k}/{n} given twice")
    if len(seen) != n:
        raise UsageError(f"a shard index outside 0..{n - 1}")
    got = sorted(int(b) for s in shards for b in s["results"])
    if got != list(range(shards[0]["blocks"])):
        raise UsageError("the shards' blocks are not exactly 0..B-1 once each (a shard cut short?)")
    merged = summarise(shards)
    write_json(args.out, merged)
    return 1 if merged["failed"] else 0


def write_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--blocks", type=int, required=True)
    r.add_argument("--cases", type=int, required=True)
    r.add_argument("--seed", type=int, required=True)
    r.add_argument("--shard", default="0/1")
    r.add_argument("--filter", default="")
    r.add_argument("--binary", default=DEFAULT_BINARY)
    r.add_argument("--out", required=True)
    m = sub.add_parser("merge")
    m.add_argument("shards", nargs="+")
    m.add_argument("--out", required=True)
    args = ap.parse_args()
    try:
        if args.cmd == "run":
            rc = cmd_run(args)
            with open(args.out) as f:
                out = json.load(f)
            return 1 if out.get("failed") else rc
        return cmd_merge(args)
    except UsageError as e:
        print(f"properties: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
