# The Pareto front of (error, time) points: the fastest setting at each error
# level. Input: whitespace columns error, time, ... sorted by error (then
# time) ascending. Output: the points that are faster than every point at
# least as accurate, then one last point at the largest error, so that a
# step line (gnuplot `with steps`) reaches across the whole range.
{
  last = $1
  if (NR == 1 || $2 < best) { best = $2; print; kept = $1 }
}
END { if (NR > 0 && last > kept) print last, best }
