# Two runs of one sweep, configuration by configuration (issue 14's test of
# the reported intervals): awk -f csv.awk -f compare_runs.awk FIRST.csv SECOND.csv
# prints one row per configuration measured in both, with each run's median
# and interval and whether each median lies inside the other run's interval,
# then (stderr) the counts and the spread of the log ratio of the medians.
function lo() { return has("apply_lo_s") && v("apply_lo_s") != "" ? v("apply_lo_s") : v("apply_q1_s") }
function hi() { return has("apply_hi_s") && v("apply_hi_s") != "" ? v("apply_hi_s") : v("apply_q3_s") }
FILENAME != current { file++; current = FILENAME }
v("status") == "ok" {
  k = v("scene") "," v("n_requested") "," v("method") "," v("boxes")
  med[file, k] = v("apply_median_s"); low[file, k] = lo(); high[file, k] = hi()
  if (file == 1) order[++count] = k
}
END {
  print "scene,n_requested,method,boxes,median_1,lo_1,hi_1,median_2,lo_2,hi_2,second_in_first,first_in_second,log_ratio"
  for (c = 1; c <= count; c++) {
    k = order[c]
    if (!((2, k) in med)) continue
    in21 = med[2, k] + 0 >= low[1, k] + 0 && med[2, k] + 0 <= high[1, k] + 0
    in12 = med[1, k] + 0 >= low[2, k] + 0 && med[1, k] + 0 <= high[2, k] + 0
    r = log(med[2, k] / med[1, k])
    both++; inside21 += in21; inside12 += in12; s += r; ss += r * r
    printf "%s,%s,%s,%s,%s,%s,%s,%d,%d,%.4f\n", k, med[1, k], low[1, k], high[1, k], med[2, k], low[2, k], high[2, k], in21, in12, r
  }
  if (both == 0) { print "compare_runs: no configuration measured in both runs" > "/dev/stderr"; exit 2 }
  printf "compare_runs: %d configurations in both; the second run's median inside the first's interval: %d; the first's inside the second's: %d; log ratio of the medians: mean %.4f, sd %.4f\n", both, inside21, inside12, s / both, sqrt(ss / both - (s / both) ^ 2) > "/dev/stderr"
}
