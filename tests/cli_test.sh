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
# Issue 12 items 6, 8, 9, 10: bad input is exit 2 with one line naming it, never "internal error".
echo '{"duration_s": 1e309, "segments": [{"t_s": 0, "type": "release"}]}' > "$tmp/huge.json"
expect 2 "number out of range" -- run --scenario-file "$tmp/huge.json" --json "$tmp/a.json"
mkdir -p "$tmp/adir"
expect 2 "not a regular file" -- run --scenario-file "$tmp/adir"
expect 2 "not a regular file" -- run --scenario step15k --param-file "$tmp/adir"
head -c 5000000 /dev/zero | tr '\0' ' ' > "$tmp/large.json"
expect 2 "larger than" -- run --scenario step15k --param-file "$tmp/large.json"
printf '{"duration_s": 1, "segments": [{"t_s": 0, "type": "bogus\\nline"}]}' > "$tmp/nl.json"
expect 2 "unknown segment type 'bogus.nline'" -- run --scenario-file "$tmp/nl.json"
echo '{"duration_s": 1, "duration_s": 2, "segments": [{"t_s": 0, "type": "release"}]}' > "$tmp/dup.json"
expect 2 "duplicate key 'duration_s'" -- run --scenario-file "$tmp/dup.json"
echo '{"duration_s": 0.00004, "segments": [{"t_s": 0, "type": "release"}]}' > "$tmp/short.json"
expect 2 "duration_s: must be in \[0.001, 900\]" -- run --scenario-file "$tmp/short.json"
expect 2 "seed" -- run --scenario step15k --seed -1
expect 2 "seed" -- run --scenario step15k --seed 18446744073709551616
echo '{"force_pid": {"multi": {"kp": -1}}}' > "$tmp/kp.json"
expect 2 "force_pid.multi.kp: must be finite and >= 0" -- run --scenario step15k --param-file "$tmp/kp.json"
echo '{"force_pid": {"multi": {"derivative_cutoff_hz": -100}}}' > "$tmp/dc.json"
expect 2 "force_pid.multi.derivative_cutoff_hz" -- run --scenario step15k --param-file "$tmp/dc.json"
echo '{"duration_s": 1, "segments": [{"t_s": 0, "type": "hold", "force_N": 1000}], "faults": [{"type": "force_stuck", "t_s": 0.1, "duration_s": 2e9}]}' > "$tmp/fd.json"
expect 2 "duration_s: must be in (0, 1e9\] s" -- run --scenario-file "$tmp/fd.json"
expect 2 "^emb-bench: --sets: no parameter set 'nosuch'" -- compare --sets nosuch --out "$tmp/cmp"
# Item 2: outputs never replace a non-regular file or follow a symlink; write failures are exit 1.
mkfifo "$tmp/fifo"
expect 2 "not a regular file" -- run --scenario step15k --json "$tmp/fifo"
[ -p "$tmp/fifo" ] || { echo "FAIL: the FIFO was replaced"; fail=$((fail+1)); }
echo victim > "$tmp/victim"
ln -s "$tmp/victim" "$tmp/link.json"
expect 2 "is a symbolic link" -- run --scenario step15k --json "$tmp/link.json"
expect 2 "not a regular file" -- run --scenario step15k --csv "$tmp/adir"
ln -s "$tmp/victim" "$tmp/out.json.tmp"  # the old writer's fixed temporary name
"$bench" run --scenario step15k --json "$tmp/out.json" >/dev/null && [ -s "$tmp/out.json" ] || { echo "FAIL: write beside a planted .tmp"; fail=$((fail+1)); }
[ "$(cat "$tmp/victim")" = victim ] || { echo "FAIL: a planted symlink was followed"; fail=$((fail+1)); }
rm -f "$tmp/out.json.tmp" "$tmp/out.json" "$tmp/link.json"
if [ -w /dev/full ]; then
  err=$("$bench" run --scenario step15k 2>&1 >/dev/full); rc=$?
  if [ $rc -ne 1 ] || ! grep -q "standard output: write failed" <<<"$err"; then
    echo "FAIL: stdout to /dev/full -> rc $rc, $err"; fail=$((fail+1)); else pass=$((pass+1)); fi
fi
if ls "$tmp"/a.* "$tmp"/*.tmp "$tmp"/.*.json.* >/dev/null 2>&1; then echo "FAIL: output file left behind"; fail=$((fail+1)); fi
"$bench" --help >/dev/null || { echo "FAIL: --help"; fail=$((fail+1)); }
"$bench" run --scenario step15k --json "$tmp/ok.json" >/dev/null && [ -s "$tmp/ok.json" ] || { echo "FAIL: good run"; fail=$((fail+1)); }
echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
