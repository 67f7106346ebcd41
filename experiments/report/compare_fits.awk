# The exponent fits of two runs of one sweep (radfmm fit-exponents --csv):
# awk -f csv.awk -f compare_fits.awk FIRST.csv SECOND.csv prints one row per
# series fitted in both, with both exponents and 95% half-widths, whether the
# two intervals overlap, and both verdicts; then (stderr) the counts.
FILENAME != current { file++; current = FILENAME }
{
  k = v("scene") "," v("method") "," v("boxes")
  b[file, k] = v("exponent"); h[file, k] = v("ci95"); verdict[file, k] = v("verdict")
  if (file == 1) order[++count] = k
}
END {
  print "scene,method,boxes,exponent_1,ci95_1,verdict_1,exponent_2,ci95_2,verdict_2,overlap"
  for (c = 1; c <= count; c++) {
    k = order[c]
    if (!((2, k) in b)) continue
    d = b[1, k] - b[2, k]
    overlap = (d < 0 ? -d : d) <= h[1, k] + h[2, k]
    both++; overlapping += overlap
    printf "%s,%s,%s,%s,%s,%s,%s,%d\n", k, b[1, k], h[1, k], verdict[1, k], b[2, k], h[2, k], verdict[2, k], overlap
  }
  if (both == 0) { print "compare_fits: no series fitted in both runs" > "/dev/stderr"; exit 2 }
  printf "compare_fits: %d series in both; intervals overlapping: %d\n", both, overlapping > "/dev/stderr"
}
