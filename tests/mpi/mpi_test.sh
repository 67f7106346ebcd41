#!/bin/sh
# radfmm over MPI ranks (issue 13), run by CTest as `mpi_ranks`:
#   tests/mpi/mpi_test.sh RADFMM SOURCE_DIR
# 1. direct split over 2 ranks writes the same result file, byte for byte,
#    as one process: each rank sums its rows in the same order (the rows are
#    only exchanged), so not even float rounding may differ. With the
#    default form factor on scene B at N = 1500 the near field (C and the
#    quadrature band) has pairs on both ranks' rows, each rank builds and
#    applies it for its own rows only, and the ranks' pair counts add up to
#    one process's: a rank that skipped its near-field rows fails both.
#    The sampled apply error (--sample-error: the ranks share its direct
#    reference) is one process's to the bit;
# 2. `run` under 2 ranks runs every configuration exactly once, on the rank
#    its index names, and rank 0 writes the complete summary;
# 3. a method that does not split over ranks is refused with exit 2 (the
#    job ends with the ranks' code: MPI_Abort in main).
# Runs as root where CI does (Open MPI asks for both variables then);
# oversubscribed, so a 1-core machine runs 2 ranks too. Open MPI keeps
# allocations until exit, which LeakSanitizer would report in the sanitizer
# build: leaks are not checked in these processes (every other ASan check is).
set -eu
radfmm=$1
src=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export ASAN_OPTIONS="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}detect_leaks=0"
# One machine: shared memory only. UCX (whose memory hooks have crashed
# MPI_Init under ASan) stays unloaded, and no single-copy transport, which
# containers often forbid (process_vm_readv)
export OMPI_MCA_pml=ob1 OMPI_MCA_btl=self,vader OMPI_MCA_osc=^ucx
export OMPI_MCA_btl_vader_single_copy_mechanism=none
mpirun="mpirun --oversubscribe -np 2"
dir=$(mktemp -d "${TMPDIR:-/tmp}/radfmm_mpi.XXXXXX")
trap 'rm -rf "$dir"' EXIT
fail() { echo "mpi_test: FAIL: $*" >&2; exit 1; }

# 1. Direct over 2 ranks against one process (default polygon form factor)
"$radfmm" solve --scene "$src/scenes/b.json" --n 1500 --method direct --iterations 3 \
  --sample-error 200 --out "$dir/one.csv" --metrics "$dir/one.json" -q
$mpirun "$radfmm" solve --scene "$src/scenes/b.json" --n 1500 --method direct --iterations 3 \
  --sample-error 200 --out "$dir/two.csv" --metrics "$dir/two.json" -q
cmp -s "$dir/one.csv" "$dir/two.csv" || fail "2-rank direct differs from one process"
grep -q '"ranks": 2' "$dir/two.json" || fail "metrics do not say 2 ranks"
grep -q '"rank_apply_seconds"' "$dir/two.json" || fail "metrics have no per-rank times"
# The near field is split, not skipped: pairs on each rank's rows, as many
# in all as one process's
for key in near_exact_pairs near_band_pairs; do
  one=$(jq ".parameters.$key" "$dir/one.json")
  two=$(jq ".parameters.$key" "$dir/two.json")
  ranks=$(jq -r ".parameters.rank_$key | map(tostring) | join(\" \")" "$dir/two.json")
  [ "$one" -gt 0 ] || fail "$key is $one in one process: this check needs a near field"
  [ "$two" = "$one" ] || fail "$key: $two over 2 ranks ($ranks), $one in one process"
  echo "$ranks" | awk '{ exit !(NF == 2 && $1 > 0 && $2 > 0) }' \
    || fail "rank_$key is '$ranks': not 2 ranks each with pairs"
done
# The candidates skipped as zero by shape (B: its walls with themselves) are
# counted over the ranks the same way (the band's may be 0 here: equal only)
for key in near_candidates_zero_by_shape near_band_candidates_zero_by_shape; do
  one=$(jq ".parameters.$key" "$dir/one.json")
  two=$(jq ".parameters.$key" "$dir/two.json")
  [ "$one" != null ] || fail "$key missing from one process's metrics"
  [ "$two" = "$one" ] || fail "$key: $two over 2 ranks, $one in one process"
done
[ "$(jq .parameters.near_candidates_zero_by_shape "$dir/one.json")" -gt 0 ] \
  || fail "near_candidates_zero_by_shape is 0 in one process: this check needs such candidates"
[ "$(jq -cS .sampled_apply_error "$dir/one.json")" = "$(jq -cS .sampled_apply_error "$dir/two.json")" ] \
  || fail "sampled apply error over 2 ranks differs from one process's: $(jq -c .sampled_apply_error.all "$dir/two.json")"
echo "mpi_test: 2-rank direct equals one process byte for byte, near field and sampled reference split over the ranks"

# 2. A sweep under 2 ranks: each configuration once, rank 0 writes the summary
cat > "$dir/t.json" <<'JSON'
{"format": "radfmm-experiment", "version": 1, "name": "t", "scenes": ["a"],
 "n": [300, 400, 500], "methods": ["direct", "slfmm"], "iterations": 2}
JSON
$mpirun "$radfmm" run "$dir/t.json" --results "$dir/results" --scenes "$src/scenes" 2> "$dir/run.err" \
  || { cat "$dir/run.err" >&2; fail "mpirun radfmm run failed"; }
summary=$dir/results/t/summary.csv
[ -f "$summary" ] || fail "no summary"
rows=$(($(wc -l < "$summary") - 1))
[ "$rows" -eq 6 ] || fail "summary has $rows rows, expected 6"
[ "$(ls "$dir/results/t/runs" | wc -l)" -eq 6 ] || fail "expected 6 run files"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  $c["status"] != "ok" { print "not ok: " $0; bad = 1 }
  { shard[$c["shard"]]++ }
  END { if (shard["0/2"] != 3 || shard["1/2"] != 3) { print "shards: 0/2 " shard["0/2"] ", 1/2 " shard["1/2"]; bad = 1 }
        exit bad }' "$summary" || fail "configurations not split 3 and 3 over the ranks"
# Each configuration on the rank its index names (index modulo 2): the
# file's order is n (300, 400, 500) by method (direct, slfmm)
for f in "$dir"/results/t/runs/*.json; do
  jq -r '[((.config.n - 300) / 100 * 2 + (if .config.method == "slfmm" then 1 else 0 end)) % 2,
          .provenance.mpi_rank] | map(tostring) | join(" ")' "$f"
done > "$dir/ranks.txt"
awk '$1 != $2 { bad = 1 } END { exit bad || NR != 6 }' "$dir/ranks.txt" \
  || fail "configurations on the wrong rank (index mod 2, rank): $(tr '\n' ';' < "$dir/ranks.txt")"
# Each direct reference computed by one rank only (reference_store.hpp): the
# ranks' "C computed" add up to the references stored, and no lock is left
refs=$dir/results/references
stored=$(ls "$refs" | grep -c '\.ref$' || true)
computed=$(sed -n 's/.*direct references: \([0-9]*\) computed.*/\1/p' "$dir/run.err" |
  awk '{ s += $1; n++ } END { print (n == 2 ? s : -1) }')
[ "$stored" -gt 0 ] && [ "$computed" -eq "$stored" ] \
  || fail "direct references: $computed computed over the ranks, $stored stored"
[ -z "$(ls "$refs" | grep -v '\.ref$' || true)" ] || fail "left in $refs: $(ls "$refs" | tr '\n' ' ')"
echo "mpi_test: 6 configurations over 2 ranks, 3 each, one summary; $stored references computed once"

# 3. Not every method splits
set +e
$mpirun "$radfmm" solve --scene "$src/scenes/a.json" --n 300 --method slfmm --out "$dir/s.csv" \
  > /dev/null 2> "$dir/slfmm.err"
code=$?
set -e
[ "$code" -eq 2 ] || fail "slfmm over 2 ranks: exit $code, expected 2 (bad input)"
grep -q "only direct splits its receivers over MPI ranks" "$dir/slfmm.err" || fail "no message"
[ ! -e "$dir/s.csv" ] || fail "an output file was written"
echo "mpi_test: slfmm over 2 ranks refused"
