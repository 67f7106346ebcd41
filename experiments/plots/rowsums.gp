# The row sums sum_j F_ij of scene B's operator, sorted, per form factor
# (issue 4): the point rule (2) exceeds 1 at the patches along the walls'
# concave edges; the polygon form factor does not. Reads
# gen/data/rowsums-SCENE-{point,polygon}.dat (fraction of patches, row sum).
load "experiments/plots/common.gp"
unset logscale
set format y "%.2f"
set xtics auto
set format x "%.0f%%"
set xlabel "patches, by decreasing row sum"
set ylabel "row sum {/Symbol S}_j F_{ij}"
set title sprintf("%s: row sums per form factor", sceneName) offset 0,-0.6
set xrange [0:100]
plot 1 with lines lc rgb '#777777' dt 2 lw 1 title 'sum = 1', \
     sprintf("%s/data/rowsums-%s-point.dat", gen, scene) using ($1 * 100):2 with lines ls 3 title 'point rule (2)', \
     sprintf("%s/data/rowsums-%s-polygon.dat", gen, scene) using ($1 * 100):2 with lines ls 2 title 'polygon (exact near pairs)'
