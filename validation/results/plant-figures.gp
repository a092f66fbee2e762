# The paper case studies' designs (CFA-ABC, paper preset, seed 1) on the MuJoCo plant (mujoco)
# beside the Euler model: path, and wheel speeds commanded and made. Data: `build/kinetune
# simulate --weights DIR/controller.json [--plant mujoco] -o plant-CASE[-euler].csv`
# (validation/results/plant.md). Run in this folder: gnuplot plant-figures.gp
set datafile separator comma
do for [format in "png svg"] {
if (format eq "svg") {
  set terminal svg size 1200,520 enhanced font 'Sans,10' linewidth 1.3
} else {
  if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
    set terminal pngcairo size 1200,520 enhanced font 'Sans,10' linewidth 1.3
  } else {
    set terminal png size 1200,520
  }
}
do for [c in "paper-circle paper-lemniscate"] {
  set output 'plant-'.c.'.'.format
  set multiplot layout 1,2 title (c.": the paper-preset design (seed 1) on the plant")
  set grid
  set key box opaque top left
  set size ratio -1
  set xlabel 'x (m)'
  set ylabel 'y (m)'
  set title 'path'
  plot 'plant-'.c.'.csv' skip 1 u 6:7 w l lw 4 lc 'gray70' t 'reference', \
       'plant-'.c.'-euler.csv' skip 1 u 3:4 w l lc 'blue' t 'Euler model', \
       'plant-'.c.'.csv' skip 1 u 3:4 w l lc 'red' t 'plant (mujoco)'
  set size noratio
  set xlabel 't (s)'
  set ylabel 'wheel speed (m/s)'
  set title 'wheel speeds on the plant: commanded and made (period means)'
  set key top right
  plot 'plant-'.c.'.csv' skip 1 u 2:23 w steps lc 'red' dt 2 t 'right, commanded', \
       'plant-'.c.'.csv' skip 1 u 2:15 w steps lc 'red' t 'right, made', \
       'plant-'.c.'.csv' skip 1 u 2:24 w steps lc 'blue' dt 2 t 'left, commanded', \
       'plant-'.c.'.csv' skip 1 u 2:16 w steps lc 'blue' t 'left, made'
  unset multiplot
}
}
