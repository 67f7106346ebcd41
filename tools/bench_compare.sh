#!/bin/sh
# make bench-compare BASE=REV: benchmark REV against the working tree.
#
# REV is built in a git worktree (Release, the same CMAKE_ARGS), its binary
# cached by commit in $BUILD/bench-base/; the head side is the working tree's
# build $BUILD/. The two binaries run interleaved, ROUNDS rounds of
# REPETITIONS repetitions each, alternating which goes first, so that load
# from elsewhere on the machine falls on both. Google Benchmark's compare.py
# reports the difference and the U test; radfmm_bench_gate gives the verdict.
#
# Settings come from the environment (the Makefile passes them): BASE BUILD
# JOBS CMAKE_ARGS FILTER ROUNDS REPETITIONS MIN_TIME THRESHOLD ALPHA ERR_RTOL
# ERR_ATOL. Exit: 0 pass, 1 regression, 2 setup failure.
set -eu

COMPARE_PY=/usr/share/benchmark/compare.py

fail() {
  echo "bench-compare: $*" >&2
  exit 2
}

[ -n "${BASE:-}" ] || fail "set BASE, e.g. make bench-compare BASE=HEAD"
[ -f "$COMPARE_PY" ] || fail "$COMPARE_PY missing: make deps (libbenchmark-tools)"
root=$(git rev-parse --show-toplevel)
cd "$root"
case "$BUILD" in /*) ;; *) BUILD="$root/$BUILD" ;; esac
start=$(date +%s)

# Identify both sides.
base=$(git rev-parse --verify --quiet "$BASE^{commit}") || fail "unknown revision '$BASE'"
base_short=$(git rev-parse --short=12 "$base")
head_short=$(git rev-parse --short=12 HEAD)
if [ -n "$(git status --porcelain)" ]; then
  head_key="$head_short-dirty"
  head_label="working tree, uncommitted changes on HEAD $head_short (build: $BUILD)"
else
  head_key=$head_short
  head_label="HEAD $head_short, clean working tree (build: $BUILD)"
fi
echo "bench-compare: base = $BASE = $base_short (git worktree build)"
echo "bench-compare: head = $head_label"
echo "bench-compare: load average $(cut -d" " -f1-3 /proc/loadavg) on $(nproc) cores (the runs interleave to share it)"

# Base: a worktree of REV, kept while its binary runs (the box benchmarks
# read scenes/ from the source folder compiled into the binary).
key=$base_short
if [ -n "${CMAKE_ARGS:-}" ]; then
  key="$key-$(printf '%s' "$CMAKE_ARGS" | cksum | cut -d' ' -f1)"
fi
cache="$BUILD/bench-base/$key"
src="$cache/src"
base_bin="$cache/radfmm_bench"
cleanup() {
  if [ -d "$src" ]; then git worktree remove --force "$src" 2>/dev/null || rm -rf "$src"; fi
  git worktree prune
}
trap cleanup EXIT
trap 'exit 2' INT TERM
mkdir -p "$cache"
cleanup
git worktree add --quiet --detach "$src" "$base"
if [ -x "$base_bin" ]; then
  echo "bench-compare: base binary cached: $base_bin"
else
  echo "bench-compare: building base in $cache/build (log: $cache/build.log)"
  # shellcheck disable=SC2086  # CMAKE_ARGS is a list of arguments
  { cmake -S "$src" -B "$cache/build" -DCMAKE_BUILD_TYPE=Release -DRADFMM_BUILD_TESTS=OFF \
      ${CMAKE_ARGS:-} &&
    cmake --build "$cache/build" -j "$JOBS" --target radfmm_bench; } > "$cache/build.log" 2>&1 ||
    { tail -n 30 "$cache/build.log"; fail "base build failed (does $base_short have radfmm_bench?)"; }
  cp "$cache/build/radfmm_bench" "$base_bin"
  rm -rf "$cache/build"
fi

# Head: the working tree's build, configured as `make build` does.
echo "bench-compare: building head in $BUILD"
# shellcheck disable=SC2086
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} > "$BUILD.configure.log" 2>&1 ||
  { cat "$BUILD.configure.log"; fail "head configure failed"; }
cmake --build "$BUILD" -j "$JOBS" --target radfmm_bench radfmm_bench_gate > "$BUILD/bench-head-build.log" 2>&1 ||
  { tail -n 30 "$BUILD/bench-head-build.log"; fail "head build failed"; }
head_bin="$BUILD/radfmm_bench"
gate="$BUILD/radfmm_bench_gate"

# Interleaved runs: odd rounds base first, even rounds head first.
out="$BUILD/bench-compare/$key-vs-$head_key"
rm -rf "$out"
mkdir -p "$out"
echo "bench-compare: filter '$FILTER', $ROUNDS rounds x $REPETITIONS repetitions per side, min time ${MIN_TIME}s; JSON in $out"
run_side() { # side round
  if [ "$1" = base ]; then bin=$base_bin; else bin=$head_bin; fi
  "$bin" --benchmark_filter="$FILTER" --benchmark_repetitions="$REPETITIONS" \
    --benchmark_min_time="$MIN_TIME" --benchmark_out="$out/$1-$2.json" \
    --benchmark_out_format=json > "$out/$1-$2.log" 2>&1 ||
    { tail -n 20 "$out/$1-$2.log"; fail "$1 binary failed in round $2"; }
  # A filter that matches nothing in one binary leaves no JSON.
  [ -s "$out/$1-$2.json" ] || echo '{"benchmarks": []}' > "$out/$1-$2.json"
}
round=1
while [ "$round" -le "$ROUNDS" ]; do
  t0=$(date +%s)
  if [ $((round % 2)) -eq 1 ]; then first=base second=head; else first=head second=base; fi
  run_side "$first" "$round"
  run_side "$second" "$round"
  echo "bench-compare: round $round/$ROUNDS ($first first) $(($(date +%s) - t0)) s"
  round=$((round + 1))
done

# Pool the rounds, let compare.py report, let the gate decide.
base_files="" head_files=""
round=1
while [ "$round" -le "$ROUNDS" ]; do
  base_files="$base_files $out/base-$round.json"
  head_files="$head_files $out/head-$round.json"
  round=$((round + 1))
done
# shellcheck disable=SC2086
"$gate" merge --out "$out/base.json" $base_files
# shellcheck disable=SC2086
"$gate" merge --out "$out/head.json" $head_files
echo
echo "== compare.py (pooled medians; U test over all $((ROUNDS * REPETITIONS)) repetitions per side)"
/usr/bin/python3 "$COMPARE_PY" --no-color -a --alpha "$ALPHA" --dump_to_json "$out/compare.json" \
  benchmarks "$out/base.json" "$out/head.json" > "$out/compare.txt" 2>&1 ||
  { cat "$out/compare.txt"; fail "compare.py failed (python3-scipy installed? make deps)"; }
sed 1d "$out/compare.txt"
echo
echo "== gate: fail if median real time > +$THRESHOLD slower with U-test p < $ALPHA, or an *error* counter"
echo "   grows beyond base * (1 + $ERR_RTOL) + $ERR_ATOL, or a head run reports an error"
status=0
"$gate" check --diff "$out/compare.json" --base "$out/base.json" --head "$out/head.json" \
  --threshold "$THRESHOLD" --alpha "$ALPHA" --err-rtol "$ERR_RTOL" --err-atol "$ERR_ATOL" ||
  status=$?
case $status in 0) verdict=pass ;; 1) verdict=regression ;; *) verdict="gate error" ;; esac
echo "bench-compare: $verdict, base $base_short vs head $head_key, exit $status after $(($(date +%s) - start)) s"
exit "$status"
