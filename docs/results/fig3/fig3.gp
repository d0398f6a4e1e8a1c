set terminal pngcairo size 900,600 font ',11'
set output 'docs/results/fig3/fig3.png'
set datafile separator ','
set logscale y
set grid
set xlabel 'iteration'
set ylabel 'sum of distances to the target [m]'
set title 'Fig. 3: 20-link arm, 30 rollouts/iteration, mean +- std over 10 seeds'
set key top right
set style fill transparent solid 0.2 noborder
plot 'docs/results/fig3/fig3_curves.csv' skip 1 using 1:(column(2)-column(3)>1e-3?column(2)-column(3):1e-3):(column(2)+column(3)) with filledcurves lc rgb '#d62728' notitle, '' skip 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'PePPcEr (isotropic)', \
  'docs/results/fig3/fig3_curves.csv' skip 1 using 1:(column(4)-column(5)>1e-3?column(4)-column(5):1e-3):(column(4)+column(5)) with filledcurves lc rgb '#ff7f0e' notitle, '' skip 1 using 1:4 with lines lw 2 lc rgb '#ff7f0e' title 'PePPcEr (diagonal)', \
  'docs/results/fig3/fig3_curves.csv' skip 1 using 1:(column(6)-column(7)>1e-3?column(6)-column(7):1e-3):(column(6)+column(7)) with filledcurves lc rgb '#1f77b4' notitle, '' skip 1 using 1:6 with lines lw 2 lc rgb '#1f77b4' title 'PoWER (static sigma)', \
  'docs/results/fig3/fig3_curves.csv' skip 1 using 1:(column(8)-column(9)>1e-3?column(8)-column(9):1e-3):(column(8)+column(9)) with filledcurves lc rgb '#17becf' notitle, '' skip 1 using 1:8 with lines lw 2 lc rgb '#17becf' title 'PoWER (adaptive per parameter)', \
  'docs/results/fig3/fig3_curves.csv' skip 1 using 1:(column(10)-column(11)>1e-3?column(10)-column(11):1e-3):(column(10)+column(11)) with filledcurves lc rgb '#2ca02c' notitle, '' skip 1 using 1:10 with lines lw 2 lc rgb '#2ca02c' title 'PoWER (adaptive per joint)', \
  'docs/results/fig3/fig3_curves.csv' skip 1 using 1:(column(12)-column(13)>1e-3?column(12)-column(13):1e-3):(column(12)+column(13)) with filledcurves lc rgb '#9467bd' notitle, '' skip 1 using 1:12 with lines lw 2 lc rgb '#9467bd' title 'CMA-ES (Hansen default lambda)', \
  'docs/results/fig3/fig3_curves.csv' skip 1 using 1:(column(14)-column(15)>1e-3?column(14)-column(15):1e-3):(column(14)+column(15)) with filledcurves lc rgb '#8c564b' notitle, '' skip 1 using 1:14 with lines lw 2 lc rgb '#8c564b' title 'CMA-ES (lambda set by --cmaes-lambda)'
