#!/usr/bin/env bash
# emb-bench on bad input: exit 2, one line on stderr naming the problem, no output file left.
set -u
bench=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0; pass=0
expect() {  # expect CODE PATTERN -- args...
  local code=$1 pattern=$2; shift 3
  local err; err=$("$bench" "$@" 2>&1 >/dev/null); local rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -q -- "$pattern" <<<"$err" || [ "$(wc -l <<<"$err")" -gt 1 ]; then
    echo "FAIL: emb-bench $* -> rc $rc, stderr: $err (wanted $code, /$pattern/)"; fail=$((fail+1))
  else pass=$((pass+1)); fi
}
expect 2 "unknown scenario 'nope'" -- run --scenario nope --json "$tmp/a.json"
expect 2 "unknown controller 'lqr'" -- run --scenario step15k --controller lqr --json "$tmp/a.json"
expect 2 "unknown loop structure" -- run --scenario step15k --loops triple
echo '{"duration_s": 1, "segments": [{"t_s": 0, "type": "hold", "force_N": 90000}]}' > "$tmp/big.json"
expect 2 "force_N: above the 60 kN" -- run --scenario-file "$tmp/big.json" --json "$tmp/a.json"
echo '{"duration_s": 1, "segments": [' > "$tmp/bad.json"
expect 2 "malformed JSON" -- run --scenario-file "$tmp/bad.json" --json "$tmp/a.json"
echo '{"duration_s": -1, "segments": [{"t_s": 0, "type": "release"}]}' > "$tmp/neg.json"
expect 2 "duration_s: must be in" -- run --scenario-file "$tmp/neg.json"
echo '{"plant": {"motor": {"resistance_ohm": 0}}}' > "$tmp/p.json"
expect 2 "plant.motor.resistance_ohm" -- run --scenario step15k --param-file "$tmp/p.json" --csv "$tmp/a.csv"
expect 2 "cannot open parameter file" -- run --scenario step15k --param-file "$tmp/missing.json"
expect 2 "no parameter set" -- run --scenario step15k --params nosuch
expect 2 "target" -- bound --target -5
expect 2 "target" -- bound --target 70000
expect 2 "seed" -- run --scenario step15k --seed abc
expect 2 "" -- frobnicate
if ls "$tmp"/a.* "$tmp"/*.tmp >/dev/null 2>&1; then echo "FAIL: output file left behind"; fail=$((fail+1)); fi
"$bench" --help >/dev/null || { echo "FAIL: --help"; fail=$((fail+1)); }
"$bench" run --scenario step15k --json "$tmp/ok.json" >/dev/null && [ -s "$tmp/ok.json" ] || { echo "FAIL: good run"; fail=$((fail+1)); }
echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
