# kinetune 0.1.0 (validation/cvode/cvode_study.cc); run in this folder: gnuplot <this file>
set datafile separator comma
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
  set terminal pngcairo size 1100,800 enhanced font 'Sans,10' linewidth 1.4
} else {
  set terminal png size 1100,800
}
set grid
set key box opaque

set output 'cvode-paths-paper-circle-kanayama.png.tmp'
set multiplot layout 2,2 title "paper-circle, Kanayama (1, 4, 2): J_{euler} = 0.002768, J_{cvode} = 0.001951"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-kanayama.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-circle-mlp-on-euler.png.tmp'
set multiplot layout 2,2 title "paper-circle, MLP designed on euler (CFA-ABC seed 1): J_{euler} = 0.001833, J_{cvode} = 0.001734"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-on-euler.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-circle-mlp-on-exact_zoh.png.tmp'
set multiplot layout 2,2 title "paper-circle, MLP designed on exact\\_zoh (CFA-ABC seed 1): J_{euler} = 0.002378, J_{cvode} = 0.001377"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-on-exact_zoh.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-circle-mlp-gradient-on-euler.png.tmp'
set multiplot layout 2,2 title "paper-circle, MLP designed on euler (CFA-ABC then Ceres seed 1): J_{euler} = 0.001901, J_{cvode} = 0.01014"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-gradient-on-euler.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-circle-mlp-gradient-on-cvode.png.tmp'
set multiplot layout 2,2 title "paper-circle, MLP designed on cvode (CFA-ABC then Ceres seed 1): J_{euler} = 2.365, J_{cvode} = 0.001479"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-circle-mlp-gradient-on-cvode.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-lemniscate-kanayama.png.tmp'
set multiplot layout 2,2 title "paper-lemniscate, Kanayama (1, 4, 2): J_{euler} = 0.00705, J_{cvode} = 0.004716"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-kanayama.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-lemniscate-mlp-on-euler.png.tmp'
set multiplot layout 2,2 title "paper-lemniscate, MLP designed on euler (CFA-ABC seed 1): J_{euler} = 0.00309, J_{cvode} = 0.06037"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-on-euler.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.png.tmp'
set multiplot layout 2,2 title "paper-lemniscate, MLP designed on exact\\_zoh (CFA-ABC seed 1): J_{euler} = 1.067, J_{cvode} = 0.001756"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-on-exact_zoh.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.png.tmp'
set multiplot layout 2,2 title "paper-lemniscate, MLP designed on euler (CFA-ABC then Ceres seed 1): J_{euler} = 0.001743, J_{cvode} = 5.882"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-gradient-on-euler.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot

set output 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.png.tmp'
set multiplot layout 2,2 title "paper-lemniscate, MLP designed on cvode (CFA-ABC then Ceres seed 1): J_{euler} = 0.03656, J_{cvode} = 0.001797"
set size ratio -1
set xlabel 'x (m)'
set ylabel 'y (m)'
set title 'path'
set key below horizontal
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'
set size noratio
set xlabel 't (s)'
set ylabel 'x (m)'
set title 'x (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:2 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:5 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:8 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:11 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'y (m)'
set title 'y (m) against time'
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:3 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:6 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:9 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:12 w l dt 3 lc 'dark-green' t 'cvode'
set ylabel 'theta (rad)'
set title 'theta (rad) against time'
plot 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:4 w l lw 2 dt 2 lc 'black' t 'reference', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:7 w l lc 'red' t 'euler', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:10 w l lc 'blue' t 'exact ZOH', 'cvode-paths-paper-lemniscate-mlp-gradient-on-cvode.csv' skip 1 u 1:13 w l dt 3 lc 'dark-green' t 'cvode'
unset multiplot
