# kinetune 0.1.0 (validation/cvode/cvode_study.cc); run in this folder: gnuplot <this file>
set datafile separator comma
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
  set terminal pngcairo size 1100,800 enhanced font 'Sans,10' linewidth 1.4
} else {
  set terminal png size 1100,800
}
set grid
set key box opaque
set output 'cvode-discretisation.png.tmp'
set logscale xy
set xlabel 'dt (s)'
set ylabel 'max_k |p_{euler}[k] - p_{cvode}[k]| (m)'
set title "Euler's error against the continuous robot (CVODE), closed loop, horizon fixed in seconds"
set key left top
set xrange [0.04:0.6]
first = 0.027040303957116353
plot 'cvode-discretisation.csv' skip 1 u 1:2 w lp pt 5 t 'paper-circle, Kanayama (1, 4, 2) (slope 1.08, fine 1.01)', 'cvode-discretisation.csv' skip 1 u 1:3 w lp pt 7 t 'paper-circle, MLP (Euler design, seed 1) (slope 1.4, fine 1.03)', 'cvode-discretisation.csv' skip 1 u 1:4 w lp pt 9 t 'paper-lemniscate, Kanayama (1, 4, 2) (slope 1.07, fine 1.01)', 'cvode-discretisation.csv' skip 1 u 1:5 w lp pt 11 t 'paper-lemniscate, MLP (Euler design, seed 1) (slope 1.15, fine 1.01)', first * x / 0.5 w l dt 2 lc 'black' t 'slope 1'
