# The report's layout check: reads paper/report.log (written with
# max_print_line large, so that no message is wrapped) and prints one line
# per overfull box and per float too large for its page, naming the float
# (Table N, Figure N) or the text, and its page; exits 1 if there is any.
#
#   awk -f experiments/report/layout_check.awk paper/report.log
#
# report.tex sets \hfuzz and \vfuzz to 1pt, so TeX reports only boxes more
# than 1pt too wide or too high, and marks every float in the log:
#   report-layout: begin table 12        (the float starts; its first number)
#   report-layout: end table             (the float has been built)
#   report-layout: table 12-12 on page 9 (written when its page ships out)
# A message between begin and end belongs to that float; one outside any
# float belongs to the text of the next page shipped ("[N" in the log).

function name(kind, first, last,   k) {
  k = kind == "table" ? "Table" : (kind == "figure" ? "Figure" : kind)
  return first == last ? k " " first : k "s " first "-" last
}

# Box contents dumped after an overfull message end at an empty line: skip
# them (they hold text like [12] that would read as a page).
skipping && /^$/ { skipping = 0; next }
skipping { next }

/^report-layout: begin / { kind = $3; first = $4; inside = 1; next }
/^report-layout: end / { inside = 0; next }
/^report-layout: [a-z]+ [0-9]+-[0-9]+ on page / {
  split($3, r, "-")
  page[$2 SUBSEP r[1]] = $6; lastnum[$2 SUBSEP r[1]] = r[2]
  next
}

# Underfull boxes pass, but their dumped contents (text like "[0, 1)")
# would read as a page: skip them the same way.
/^Underfull \\[hv]box / { skipping = 1; next }

# TeX may report boxes within \hfuzz too (when \hbadness asks it to): the
# limit is 1pt whatever the settings.
/^Overfull \\[hv]box \([0-9.]+pt too / {
  x = $0; sub(/^Overfull \\[hv]box \(/, "", x); sub(/pt.*/, "", x)
  if (x + 0 <= 1) { skipping = 1; next }
}

/^Overfull \\[hv]box / || /^LaTeX Warning: Float too large for page/ {
  if (/^Overfull/) {
    what = $0
    sub(/^Overfull \\hbox \(/, "overfull hbox, ", what)
    sub(/^Overfull \\vbox \(/, "overfull vbox, ", what)
    sub(/\) /, " (", what)
    what = what ")"
    skipping = 1
  } else {
    what = $0
    sub(/^LaTeX Warning: /, "", what)
    sub(/\.$/, "", what)
    what = tolower(substr(what, 1, 1)) substr(what, 2)
  }
  ++n
  if (inside) where[n] = kind SUBSEP first
  else { where[n] = ""; pending[n] = 1 }
  # Widths to a tenth of a point
  while (match(what, /[0-9]+\.[0-9][0-9]+pt/)) what = substr(what, 1, RSTART - 1) sprintf("%.1f", substr(what, RSTART, RLENGTH - 2)) "pt" substr(what, RSTART + RLENGTH)
  msg[n] = what
  next
}

# A page ships out: text messages waiting for a page get this one.
/\[[0-9]+/ {
  line = $0
  while (match(line, /\[[0-9]+/)) {
    p = substr(line, RSTART + 1, RLENGTH - 1)
    for (i = 1; i <= n; i++) if (pending[i]) { textpage[i] = p; pending[i] = 0 }
    line = substr(line, RSTART + RLENGTH)
  }
}

END {
  for (i = 1; i <= n; i++) {
    if (where[i] == "") {
      printf "report layout: text on page %s: %s\n", (i in textpage ? textpage[i] : "?"), msg[i]
    } else {
      # A float with several captions carries several numbers
      split(where[i], w, SUBSEP)
      pg = (where[i] in page) ? page[where[i]] : "?"
      last = (where[i] in lastnum) ? lastnum[where[i]] : w[2]
      printf "report layout: %s on page %s: %s\n", name(w[1], w[2], last), pg, msg[i]
    }
  }
  exit n > 0 ? 1 : 0
}
