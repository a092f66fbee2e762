# ECDF of J of the recipe and of the robust design on held-out paths (validation/results/
# robust_design.md): gnuplot -e "out='validation/results/robust_design'" validation/general/robust/ecdf.gp
if (!exists("out")) out = "validation/results/robust_design"
data = out . "-ecdf.dat"
set xlabel "J (eq. 38) of one perturbed run"
set ylabel "fraction of runs with a lower J"
set logscale x
set xrange [0.0003:0.3]
set key top left
set grid
set title "kinetune robustness on 20 held-out paths, 100 runs each, design seeds 1-3 pooled"
set terminal pngcairo size 900,560
set output out . ".png"
plot data index 0 with lines lw 2 lc rgb "#1f77b4" title "recipe, default sizes", \
     data index 1 with lines lw 2 lc rgb "#ff7f0e" title "robust design, default sizes", \
     data index 2 with lines lw 2 dt 2 lc rgb "#1f77b4" title "recipe, strong sizes", \
     data index 3 with lines lw 2 dt 2 lc rgb "#ff7f0e" title "robust design, strong sizes"
set terminal svg size 900,560
set output out . ".svg"
replot
