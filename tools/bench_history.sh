#!/bin/sh
# Appends one benchmark run to the regression history (`make bench`):
#
#   tools/bench_history.sh RUN.json HISTORY.csv COMMIT DIRTY
#
# One row per benchmark of RUN.json (Google Benchmark's JSON, aggregates
# only): the commit and whether the tree was dirty, the run's date, the CPU
# (model name from /proc/cpuinfo, the cores), the benchmark's median real
# time in ms and its user counters (median aggregate) as name=value pairs
# separated by ';' (one field, so that the column count never changes).
# The header is written when HISTORY.csv does not exist. Needs jq
# (`make deps-report` installs it).
set -eu
run=$1 history=$2 commit=$3 dirty=$4
command -v jq > /dev/null || { echo "bench_history.sh: jq not found (make deps-report installs it); $history not appended" >&2; exit 2; }
[ -s "$run" ] || { echo "bench_history.sh: $run: no benchmark output" >&2; exit 2; }
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2> /dev/null | head -1 | tr -d ',')
rows=$(jq -r --arg commit "$commit" --arg dirty "$dirty" --arg cpu "${cpu:-unknown}" '
  (.context.date) as $date | (.context.num_cpus) as $cores |
  (.benchmarks[] | select(.aggregate_name == "median")) as $b |
  ({"ns": 1e-6, "us": 1e-3, "ms": 1, "s": 1e3}[$b.time_unit]) as $toMs |
  [$commit, $dirty, $date, ($cpu + " (" + ($cores | tostring) + " cores)"),
   ($b.run_name | sub("/real_time$"; "")), ($b.real_time * $toMs | tostring),
   ([$b | to_entries[] | select(.key as $k | ["name", "family_index",
      "per_family_instance_index", "run_name", "run_type", "repetitions", "repetition_index",
      "threads", "aggregate_name", "aggregate_unit", "iterations", "real_time", "cpu_time",
      "time_unit"] | index($k) | not) | "\(.key)=\(.value)"] | join(";"))]
  | join(",")' "$run")
[ -n "$rows" ] || { echo "bench_history.sh: $run has no median aggregates (run with --benchmark_repetitions)" >&2; exit 2; }
[ -s "$history" ] || echo "commit,dirty,date,cpu,benchmark,median_ms,counters" > "$history"
printf '%s\n' "$rows" >> "$history"
echo "appended $(printf '%s\n' "$rows" | wc -l) benchmarks to $history"
