# Provenance of the report's results: every experiment's summary.csv
# (commit, dirty, date columns) -> \newcommand lines: the commits with how
# many runs each, the real time span of the runs, and, when make
# experiments recorded when it started (STARTED in the environment, UTC
# ISO time from load.txt), how many runs it made and how many it reused.
# Rows without a date, and extrapolated direct rows (they carry the date of
# the measured run they scale), are not runs.

function mac(name, value) { printf "\\newcommand{\\%s}{%s}\n", name, value }
function when(d) { return substr(d, 1, 10) " " substr(d, 12, 5) }
function plural(n, one, many) { return n " " (n == 1 ? one : many) }

{
  d = v("date")
  if (d == "" || (has("status") && v("status") == "extrapolated") || (has("extrapolated") && v("extrapolated") == "1")) next
  c = substr(v("commit"), 1, 12)
  runs++
  if (!(c in perCommit)) order[++nc] = c
  perCommit[c]++
  if (!(c in cfirst) || d < cfirst[c]) cfirst[c] = d
  if (d > clast[c]) clast[c] = d
  if (first == "" || d < first) first = d
  if (d > last) last = d
  if (v("dirty") == "true") dirty++
  if (started != "" && d < started) reused++
}
BEGIN { started = ENVIRON["STARTED"] }

END {
  list = ""
  for (i = 1; i <= nc; i++) list = list (i == 1 ? "" : ", ") order[i]
  mac("Commit", list == "" ? "n/a" : list)
  mac("CommitCount", nc)
  mac("ConfigCount", runs)
  mac("DirtyNote", dirty ? sprintf(", %s with uncommitted changes in the working tree", plural(dirty, "run", "runs")) : "")
  span = first == "" ? "n/a" : (substr(first, 1, 10) == substr(last, 1, 10) ? \
    when(first) " to " substr(last, 12, 5) " UTC" : when(first) " UTC to " when(last) " UTC")
  mac("RunDates", span)
  if (nc == 1) by = sprintf("all at commit \\texttt{%s}", order[1])
  else {
    by = sprintf("at %d commits:", nc)
    for (i = 1; i <= nc; i++)
      by = by sprintf("%s \\texttt{%s} (%s, %s to %s)", (i == 1 ? "" : ";"), order[i], \
        plural(perCommit[order[i]], "run", "runs"), when(cfirst[order[i]]), when(clast[order[i]]))
  }
  if (started == "")
    reuse = "No record of when the last \\texttt{make experiments} started was found (\\texttt{load.txt}), so its new and reused runs cannot be told apart."
  else if (reused == runs)
    reuse = sprintf("The last \\texttt{make experiments} (started %s UTC) reused all of them: none was rerun.", when(started))
  else if (reused == 0)
    reuse = sprintf("All of them ran in the last \\texttt{make experiments}, started %s UTC; none was reused.", when(started))
  else
    reuse = sprintf("The last \\texttt{make experiments}, started %s UTC, ran %d of them and reused %d from earlier runs.", when(started), runs - reused, reused)
  mac("ProvenanceSentence", sprintf("The %d runs behind this report date from %s, %s. %s", runs, span, by, reuse))
}
