set terminal pngcairo size 900,650
set output 'generalisation-2hz.png'
set logscale xy
set grid
set key left top noenhanced
set title 'Held-out paths: design general (median of seeds) vs Kanayama tuned on each path' noenhanced
set xlabel 'J, Kanayama tuned on the path'
set ylabel 'J, design general'
plot x title 'equal J' dt 2 lc 'gray', 'generalisation-paths.dat' using 3:2 with points pt 7 ps 1.3 lc 'blue' title 'one held-out path (below the line: general wins)'
unset output
set terminal svg size 900,650
set output 'generalisation-2hz.svg'
set logscale xy
set grid
set key left top noenhanced
set title 'Held-out paths: design general (median of seeds) vs Kanayama tuned on each path' noenhanced
set xlabel 'J, Kanayama tuned on the path'
set ylabel 'J, design general'
plot x title 'equal J' dt 2 lc 'gray', 'generalisation-paths.dat' using 3:2 with points pt 7 ps 1.3 lc 'blue' title 'one held-out path (below the line: general wins)'
unset output
