# Shell helpers shared by the experiment scripts (sourced, not run).

# Median of comma-separated numbers on stdin.
median() { tr ',' '\n' | sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }

# First value of "key": in a metrics JSON, or empty when absent.
field() { { grep -o "\"$1\": [^,}]*" "$2" || true; } | head -1 | sed 's/.*: //; s/"//g'; }

# Median apply time of a metrics JSON.
apply_median() { tr -d '\n ' < "$1" | grep -o '"apply_seconds":\[[^]]*\]' | sed 's/.*\[//; s/\]//' | median; }

# "commit,dirty,date" of a metrics JSON.
provenance() { echo "$(field git_commit "$1"),$(field git_dirty "$1"),$(field date "$1")"; }
