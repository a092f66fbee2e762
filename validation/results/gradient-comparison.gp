# Best J against wall time, seed 1 of each solver (gradient_comparison).
set datafile separator ','
set terminal pngcairo size 1400,560
set output 'gradient-comparison.png'
set multiplot layout 1,2
set termoption noenhanced
set logscale xy
set xlabel 'wall time (s)'
set ylabel 'best J'
set key top right font ',9'
set grid
set title 'paper-circle'
set yrange [0.00145446:10]
plot 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-circle' && strcol(2) eq 'CFA-ABC paper' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'CFA-ABC paper', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-circle' && strcol(2) eq 'CFA-ABC kinetune' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'CFA-ABC kinetune', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-circle' && strcol(2) eq 'ceres' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'ceres', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-circle' && strcol(2) eq 'ipopt' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'ipopt', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-circle' && strcol(2) eq 'cfa_abc_then_ceres' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'cfa_abc_then_ceres', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-circle' && strcol(2) eq 'CFA-ABC 1000 then Ceres 12 (radius 10)' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'CFA-ABC 1000 then Ceres 12 (radius 10)', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-circle' && strcol(2) eq 'ceres multi-start 2' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'ceres multi-start 2', 0.00181808 with lines dt 2 lc 'black' title 'open-loop bound'
set title 'paper-lemniscate'
set yrange [0.00104964:10]
plot 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-lemniscate' && strcol(2) eq 'CFA-ABC paper' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'CFA-ABC paper', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-lemniscate' && strcol(2) eq 'CFA-ABC kinetune' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'CFA-ABC kinetune', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-lemniscate' && strcol(2) eq 'ceres' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'ceres', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-lemniscate' && strcol(2) eq 'ipopt' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'ipopt', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-lemniscate' && strcol(2) eq 'cfa_abc_then_ceres' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'cfa_abc_then_ceres', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-lemniscate' && strcol(2) eq 'CFA-ABC 1000 then Ceres 12 (radius 10)' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'CFA-ABC 1000 then Ceres 12 (radius 10)', 'gradient-comparison-history.csv' using (strcol(1) eq 'paper-lemniscate' && strcol(2) eq 'ceres multi-start 2' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title 'ceres multi-start 2', 0.00131204 with lines dt 2 lc 'black' title 'open-loop bound'
unset multiplot
