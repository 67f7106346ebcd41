#!/bin/sh
# Deliberate faults: does the test suite catch them? Each fault below is a
# small change to the source, of the kind a slip makes (a sign, a clamp, a
# loop bound, a cutoff). For each, a copy of the working tree gets that one
# change, is built (ccache: only the touched files recompile) and runs the
# whole GoogleTest suite; the table says which tests failed. A fault no test
# catches is a hole in the suite: the script then exits 1. A fault whose
# pattern no longer matches the source (the code moved) is reported as such
# and also fails the check, so the list is kept up to date.
#
#   tools/fault_check.sh [WORK]     (make fault-check; not part of make test)
#
# WORK (default .fault-check/ in the tree, ignored by git) holds the copy and
# its build. It must sit under CCACHE_BASEDIR (/work on the shared machine)
# for the cache to be shared with the normal build.
set -eu

SRC=$(cd "$(dirname "$0")/.." && pwd)
WORK=${1:-$SRC/.fault-check}
TREE=$WORK/tree
# The build inside the copy as build/, as in the tree itself: with
# CCACHE_BASEDIR the compiler's paths are then the same relative ones and
# the library's objects come from the cache (the tests' do not: they carry
# the copy's RADFMM_SOURCE_DIR)
BUILD=$TREE/build
JOBS=${JOBS:-2}
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-/work}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}

# name|file|perl substitution (applied to the file as one string); in the
# order of their rebuild cost (a header many files include comes last)
FAULTS='mean-error-per-patch|src/analysis/errors.cpp|s/s\.meanAbs = diff\.abs\(\)\.mean\(\);/s.meanAbs = diff.abs().rowwise().maxCoeff().mean();/
pseudo-inverse-cutoff|src/surfaces/fit.cpp|s/const double threshold = cutoff \* stats\.sigmaMax;/const double threshold = 1e3 * cutoff * stats.sigmaMax;/
box-neighbourhood-off-by-one|src/boxes/box_grid.cpp|s/for \(int dz = -1; dz <= 1; \+\+dz\)/for (int dz = -1; dz < 1; ++dz)/
near-field-sign|src/methods/near_field_correction.cpp|s/y\.noalias\(\) \+= correction_\.c \* x;/y.noalias() -= correction_.c * x;/
m2l-offset-key-without-size-ratio|src/methods/m2l_offsets.cpp|s/quantise\(tree\.halfWidth\[s\] \/ ht\)\}/0}/
m2l-per-offset-scale|src/methods/m2l_per_offset.cpp|s/1\.0 \/ \(h \* h\)/1.0 \/ h/
m2l-dense-offset-sign|src/methods/m2l_kernel.hpp|s/dc\[0\] \+ hs \* u\.x\[b\]/-dc[0] + hs * u.x[b]/
gather4-receiver-normal|src/kernel/p2p.hpp|s/sz\[j\] - pz\[1\], qx\[1\]/sz[j] - pz[1], qx[0]/
m2l-tasks-split-targets|src/methods/m2l_per_offset.cpp|s/if \(covered_\[static_cast<size_t>\(k\)\]\) task\.push_back\(k\);/if (covered_[static_cast<size_t>(k)]) task.push_back(k);\n      if (task.size() >= static_cast<size_t>(taskEntries)) closeTask();/
range-finder-no-residual-check|src/methods/m2l_low_rank.cpp|s/if \(!\(residual <= 0\.5 \* tolerance \* s0\)\) continue;/(void)residual;/
m2l-partly-covered-index|src/methods/mlfmm.cpp|s/covered\[static_cast<size_t>\(first\) \+ j\]/covered[j]/
two-sided-source-clamp|src/kernel/form_factor.hpp|s/const Real cb = b > Real\(0\) \? b : Real\(0\);/const Real cb = b > Real(0) ? b : -b;/
two-sided-receiver-clamp|src/kernel/form_factor.hpp|s/const Real ca = a > Real\(0\) \? a : Real\(0\);/const Real ca = a > Real(0) ? a : -a;/'

echo "fault-check: copying $SRC into $TREE"
rm -rf "$TREE"
mkdir -p "$TREE"
(cd "$SRC" && git ls-files -co --exclude-standard -z | grep -zv '^\.fault-check/' |
   xargs -0 tar cf - --no-recursion) | (cd "$TREE" && tar xf -)
# git_info.cmake asks git for the commit: the copy is no checkout, and git
# must not find the real one above it (the commit reads "unknown")
export GIT_CEILING_DIRECTORIES=$WORK

cmake -S "$TREE" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRADFMM_BUILD_BENCH=OFF \
  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache > "$WORK/configure.log" 2>&1 ||
  { cat "$WORK/configure.log"; exit 1; }

# Builds the tree and runs the suite; the failed tests' names into $1.
run_suite() {
  out=$1
  if ! cmake --build "$BUILD" -j "$JOBS" > "$WORK/build.log" 2>&1; then
    echo "(build failed)" > "$out"
    return
  fi
  (cd "$BUILD" && ./radfmm_tests --gtest_brief=1 > "$WORK/tests.log" 2>&1) || true
  sed -n 's/^\[  FAILED  \] \([A-Za-z0-9_/.]*\).*/\1/p' "$WORK/tests.log" | sort -u > "$out"
}

echo "fault-check: the unchanged tree"
run_suite "$WORK/baseline.failed"
if [ -s "$WORK/baseline.failed" ]; then
  echo "fault-check: the unchanged tree already fails:"; cat "$WORK/baseline.failed"; exit 1
fi

status=0
table=$WORK/table.txt
printf '%-30s %7s  %s\n' "fault" "caught" "by (first 4 of the failed tests)" > "$table"
echo "$FAULTS" | while IFS='|' read -r name file subst; do
  [ -n "$name" ] || continue
  echo "fault-check: $name ($file)"
  cp "$SRC/$file" "$TREE/$file"
  perl -0pi -e "$subst" "$TREE/$file"
  if cmp -s "$SRC/$file" "$TREE/$file"; then
    printf '%-30s %7s  %s\n' "$name" "-" "PATTERN NOT FOUND in $file: update tools/fault_check.sh" >> "$table"
    echo 1 > "$WORK/status"
    continue
  fi
  run_suite "$WORK/$name.failed"
  cp "$SRC/$file" "$TREE/$file"
  count=$(grep -vc '^(build failed)$' "$WORK/$name.failed" || true)
  if grep -q '^(build failed)$' "$WORK/$name.failed"; then
    printf '%-30s %7s  %s\n' "$name" "-" "BUILD FAILED (see $WORK/build.log)" >> "$table"
    echo 1 > "$WORK/status"
  elif [ "$count" -eq 0 ]; then
    printf '%-30s %7s  %s\n' "$name" "0" "NOT CAUGHT" >> "$table"
    echo 1 > "$WORK/status"
  else
    printf '%-30s %7s  %s\n' "$name" "$count" "$(head -n 4 "$WORK/$name.failed" | tr '\n' ' ')" >> "$table"
  fi
done
# The unchanged sources back, so that the next run starts from them
cmake --build "$BUILD" -j "$JOBS" > "$WORK/build.log" 2>&1 || true
echo
cat "$table"
echo "(every failed test per fault: $WORK/FAULT.failed)"
[ -f "$WORK/status" ] && { rm -f "$WORK/status"; exit 1; }
exit $status
