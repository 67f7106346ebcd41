# Shared by the report's plots: terminal, one style per method, helpers.
# Every plot script is run as
#   gnuplot -e "gen='paper/generated'; out='paper/figures/NAME.pdf'; scene='a'" experiments/plots/NAME.gp
# and reads the data files of experiments/report/data.sh under gen/data.

# fontscale 1: pdfcairo would halve the fonts (its default is 0.5), 4 pt in print
set terminal pdfcairo enhanced color font "Latin Modern Sans,7" fontscale 1 size 3.15in,3in linewidth 1
set output out

# The methods in plot order, as data.sh names their files, and their looks
# (Okabe-Ito colours: distinct for colour-blind readers and in grey). The
# order is csv.awk's METHOD list: the seed's four (1-4), then the
# multi-level FMM (5, downward triangles). A method without data files
# (mlfmm in results made before it joined the experiments) is left out
# of every plot and its key.
methods = "direct pre-fmm-s pre-fmm-r slfmm mlfmm"
nmethods = words(methods)
array mlabel[5] = ["direct", "pre-FMM S", "pre-FMM R", "SLFMM", "MLFMM"]
array mcolor[5] = ["#000000", "#0072B2", "#E69F00", "#D55E00", "#009E73"]
array mfilled[5] = [7, 5, 9, 13, 11]
array mopen[5] = [6, 4, 8, 12, 10]
# Methods with boxes and the cost model's K (the others have no K)
boxmethod(i) = (i >= 2 && i <= 4)
do for [i = 1:nmethods] {
  set style line i lc rgb mcolor[i] pt mfilled[i] ps 0.55 lw 1.3
  set style line 10 + i lc rgb mcolor[i] pt mopen[i] ps 0.7 lw 1 dt 2
  set style line 20 + i lc rgb mcolor[i] lw 0.9 dt (6, 4)
  set style line 30 + i lc rgb mcolor[i] pt 2 ps 0.6 lw 0.9 dt 3
}
sceneName = (scene eq "a") ? "scene A" : (scene eq "b") ? "scene B" : scene

# A data file with at least one line (gnuplot stops on an empty one).
nonempty(f) = int(system(sprintf("test -s '%s' && echo 1 || echo 0", f)))
data(kind, i) = sprintf("%s/data/%s-%s-%s.dat", gen, kind, scene, word(methods, i))

# The seed's threshold of visible error: one step of an 8-bit channel.
visible = 1.0 / 255

set logscale xy
set format y "10^{%L}"
# N axes: readable sizes rather than powers of ten.
set xtics ("1k" 1e3, "2k" 2e3, "5k" 5e3, "10k" 1e4, "20k" 2e4, "50k" 5e4, "100k" 1e5, \
           "200k" 2e5, "500k" 5e5, "1M" 1e6, "2M" 2e6, "5M" 5e6)
set grid xtics ytics mxtics mytics lc rgb "#dddddd" lw 0.5, lc rgb "#f0f0f0" lw 0.5
set border lw 0.8
# Keys below the plot, never over the data.
set key outside bottom center vertical maxrows 5 Left reverse samplen 1.6 spacing 0.95 width -2 font ",6"
set tics nomirror out scale 0.6
set autoscale xfix
set offsets graph 0.04, graph 0.04, 0, 0
set mytics 10
