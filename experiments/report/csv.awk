# Shared by the report scripts (awk -f csv.awk -f SCRIPT.awk FILE.csv ...):
# columns by header name, the methods' display names, LaTeX number formats.
# Plain POSIX awk (Debian's mawk): no gawk extensions.

BEGIN {
  FS = ","
  # The seed's threshold of visible error: one step of an 8-bit channel.
  VISIBLE = 1 / 255
  # Accuracy rankings use sizes from here up: below, most boxes hold no more
  # patches than P or M and are exact, which would rank methods by exactness.
  RANK_MIN_N = 10000
  # Every method in the report's order (the plots' order too: common.gp):
  # the seed's direct and three box methods, then the multi-level FMM.
  # METHOD[1..NMETHODS]; the seed's box methods are METHOD[2..4].
  NMETHODS = split("direct pre-fmm-s pre-fmm-r slfmm mlfmm", METHOD, " ")
}

# Each file's header names its columns; no script sees a header line.
FNR == 1 {
  split("", col)
  for (i = 1; i <= NF; i++) col[$i] = i
  next
}

# Field `name` of the current row; a missing column is an error, not an empty value.
function v(name) {
  if (!(name in col)) {
    printf "report: %s has no column '%s'\n", FILENAME, name > "/dev/stderr"
    exit 2
  }
  return $(col[name])
}

# Whether the current file has column `name` (for columns other branches may add).
function has(name) { return name in col }

# A row of a run that produced numbers (measured, or an extrapolated direct time).
function ok() { return v("status") == "ok" }

function label(m) {
  if (m == "direct") return "direct"
  if (m == "pre-fmm-s") return "pre-FMM S"
  if (m == "pre-fmm-r") return "pre-FMM R"
  if (m == "slfmm") return "SLFMM"
  if (m == "mlfmm") return "MLFMM"
  return m
}

# Macro-safe names (letters only) of methods and scenes.
function mname(m) {
  if (m == "direct") return "Direct"
  if (m == "pre-fmm-s") return "PreS"
  if (m == "pre-fmm-r") return "PreR"
  if (m == "slfmm") return "Slfmm"
  if (m == "mlfmm") return "Mlfmm"
  return m
}
function sname(s) { return toupper(s) }

function abs(x) { return x < 0 ? -x : x }

# 1.5e-07 -> $1.5\times10^{-7}$; "" -> --.
function sci(x,   s, parts, e) {
  if (x == "") return "--"
  x += 0
  if (x == 0) return "$0$"
  s = sprintf("%.1e", x)
  split(s, parts, "e")
  e = parts[2] + 0
  if (e == 0) return "$" parts[1] "$"
  return "$" parts[1] "{\\times}10^{" e "}$"
}

# Seconds as milliseconds with three significant digits.
function ms(t,   x) {
  if (t == "") return "--"
  x = t * 1000
  if (x >= 100) return sprintf("%.0f", x)
  return sprintf("%.3g", x)
}

# A factor: two significant digits below 100, whole up to 1000, then sci().
function factor(x) {
  if (x == "") return "n/a"
  x += 0
  if (x < 100) return sprintf("%.2g", x)
  if (x < 1000) return sprintf("%.0f", x)
  return sci(x)
}

function ratio(x) {
  if (x == "") return "--"
  return x >= 100 ? sprintf("%.0f", x) : sprintf("%.1f", x)
}

# Bold when the error is visible (above 1/255).
function sci_mark(x) {
  if (x != "" && x + 0 > VISIBLE) return "{\\boldmath" sci(x) "}"
  return sci(x)
}

# A power of ten as such: 1e-06 -> $10^{-6}$; otherwise as sci().
function pow10(x,   s, parts) {
  if (x == "") return "--"
  s = sprintf("%.0e", x + 0)
  split(s, parts, "e")
  if (parts[1] == "1" && sprintf("%.3g", x + 0) + 0 == sprintf("%.3g", s + 0) + 0) return "$10^{" parts[2] + 0 "}$"
  return sci(x)
}
