#!/usr/bin/python3
"""The sharded property campaign (tests/properties/campaign.py, issue 18 item 1): the merge of four
shards equals the serial run (timing aside), in any order of the files; the merge refuses a missing,
repeated or foreign shard by name (exit 2). Usage: test_campaign.py PATH/emb_property_tests"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "campaign.py")
# Two fast properties, so that the test runs in seconds; campaign.py's logic does not depend on which.
FILTER = "supervisor state machine against its reference model,command bridging window"


def run(*args):
    return subprocess.run(["/usr/bin/python3", SCRIPT, *args], capture_output=True, text=True)


def main():
    binary = sys.argv[1]
    failures = []
    with tempfile.TemporaryDirectory() as d:
        common = ["--blocks", "6", "--cases", "3", "--seed", "4242", "--filter", FILTER, "--binary", binary]
        serial = os.path.join(d, "serial.json")
        r = run("run", *common, "--out", serial)
        if r.returncode != 0:
            print(r.stderr)
            return 1
        shards = []
        for k in range(4):
            path = os.path.join(d, f"shard{k}.json")
            r = run("run", *common, "--shard", f"{k}/4", "--out", path)
            if r.returncode != 0:
                failures.append(f"shard {k}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
            shards.append(path)
        merged = os.path.join(d, "merged.json")
        r = run("merge", shards[3], shards[1], shards[0], shards[2], "--out", merged)
        if r.returncode != 0:
            failures.append(f"merge: exit {r.returncode}: {r.stderr.strip()}")
        else:
            a, b = (json.load(open(p)) for p in (serial, merged))
            a.pop("cost")
            b.pop("cost")
            if a != b:
                failures.append("the merge of four shards differs from the serial run")
            if len(a["properties"]) != 2 or any(p["blocks_passed"] != 6 for p in a["properties"].values()):
                failures.append(f"expected two properties passing 6 blocks each: {a['properties']}")
        for args, want in ((["merge", shards[0], shards[2], shards[3]], "shard 1/4 is missing"),
                           (["merge", shards[0], shards[1], shards[1], shards[2], shards[3]], "shard 1/4 given twice"),
                           (["merge", serial], "not a property shard")):
            r = run(*args, "--out", os.path.join(d, "x.json"))
            if r.returncode != 2 or want not in r.stderr:
                failures.append(f"{' '.join(args[:1])} {want}: exit {r.returncode}, '{r.stderr.strip()}'")
        foreign = json.load(open(shards[1]))
        foreign["seed"] = 1
        fpath = os.path.join(d, "foreign.json")
        json.dump(foreign, open(fpath, "w"))
        r = run("merge", shards[0], fpath, shards[2], shards[3], "--out", os.path.join(d, "x.json"))
        if r.returncode != 2 or "disagree on \"seed\"" not in r.stderr:
            failures.append(f"foreign shard: exit {r.returncode}, '{r.stderr.strip()}'")
        r = run("run", *common, "--shard", "4/4", "--out", os.path.join(d, "x.json"))
        if r.returncode != 2 or "--shard" not in r.stderr:
            failures.append(f"--shard 4/4: exit {r.returncode}, '{r.stderr.strip()}'")
    for f in failures:
        print("FAIL:", f)
    print("property campaign shards:", "FAILED" if failures else "passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
