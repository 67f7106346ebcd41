#!/bin/sh
# Self-check of radfmm_bench_gate (CTest: bench_gate_selfcheck) on the
# hand-written runs in tools/fixtures/ and compare.py's reports of them
# (tools/fixtures/README.md). Usage: bench_gate_selfcheck.sh GATE FIXTURES
set -u
gate=$1
fx=$2
failed=0

expect() { # exit-code case [gate options]
  want=$1 case=$2
  shift 2
  "$gate" check --diff "$fx/diff_$case.json" --base "$fx/base.json" --head "$fx/head_$case.json" \
    "$@" > /dev/null
  got=$?
  if [ "$got" -eq "$want" ]; then
    echo "ok   $case $*: exit $got"
  else
    echo "FAIL $case $*: exit $got, expected $want"
    failed=1
  fi
}

expect 0 same                   # noise only
expect 1 slow                   # directFloat +30%, p = 0.0004
expect 0 slow --threshold 0.40  # ... under a 40% threshold
expect 0 slow_noisy             # slfmmA median +19% but p = 0.09
expect 1 slow_noisy --alpha 0.1 # ... significant at alpha = 0.1
expect 1 error_grew             # rel_l2_error 3.5e-6 -> 7.0e-6
expect 0 error_grew --err-rtol 1.5
expect 0 error_grew --err-atol 4e-6
expect 0 error_reorder           # max_abs_error +4%, within ERR_RTOL = 0.05
expect 1 error_reorder --err-rtol 0 --err-atol 0
expect 1 error_nan               # rel_l2_error NaN in one repetition (bare NaN in the JSON)
expect 1 run_error              # one head repetition SkipWithError'd

# merge pools repetitions and adds the pooled median.
tmp=$(mktemp)
if "$gate" merge --out "$tmp" "$fx/base.json" "$fx/head_slow.json" &&
  grep -q '"repetitions": 18' "$tmp" &&
  grep -q '"name": "directFloat/8000/1/real_time_median"' "$tmp" &&
  grep -q '"real_time": 14.475' "$tmp"; then
  echo "ok   merge"
else
  echo "FAIL merge"
  failed=1
fi
rm -f "$tmp"

# Bad input is exit 2, not a pass.
"$gate" check --diff /nonexistent --base "$fx/base.json" --head "$fx/base.json" 2> /dev/null
if [ $? -eq 2 ]; then echo "ok   missing input: exit 2"; else echo "FAIL missing input"; failed=1; fi

exit "$failed"
