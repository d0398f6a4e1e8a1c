set terminal pngcairo size 900,560 font ',11'
set output 'docs/results/fig4/fig4.png'
set datafile separator ','
set grid
set xrange [0.5:12.5]
set xtics 1
set key top left
set xlabel 'latent dimensions n'
set ylabel 'sum of distances [m], iterations 450-500'
set title 'Fig. 4: 12-link arm, PePPcEr (diagonal), mean +- std over 10 seeds'
plot 'docs/results/fig4/fig4.csv' skip 1 using 1:2:3 with yerrorlines lw 2 pt 7 lc rgb '#d62728' title 'PePPcEr (diagonal)', 1.038808 with lines lw 2 dt 2 lc rgb '#1f77b4' title 'PoWER (static sigma) (1.039 +- 0.058)', 0.980926 with lines lw 1 dt 3 lc rgb '#1f77b4' notitle, 1.096690 with lines lw 1 dt 3 lc rgb '#1f77b4' notitle, 0.268372 with lines lw 2 dt 2 lc rgb '#17becf' title 'PoWER (adaptive per parameter) (0.268 +- 0.080)', 0.188343 with lines lw 1 dt 3 lc rgb '#17becf' notitle, 0.348401 with lines lw 1 dt 3 lc rgb '#17becf' notitle, 3.191948 with lines lw 2 dt 2 lc rgb '#2ca02c' title 'PoWER (adaptive per joint) (3.192 +- 1.318)', 1.874425 with lines lw 1 dt 3 lc rgb '#2ca02c' notitle, 4.509472 with lines lw 1 dt 3 lc rgb '#2ca02c' notitle, 1.209260 with lines lw 2 dt 2 lc rgb '#9467bd' title 'CMA-ES (Hansen default lambda) (1.209 +- 0.272)', 0.937070 with lines lw 1 dt 3 lc rgb '#9467bd' notitle, 1.481449 with lines lw 1 dt 3 lc rgb '#9467bd' notitle, 1.405426 with lines lw 2 dt 2 lc rgb '#ff7f0e' title 'CMA-ES (lambda set by --cmaes-lambda) (1.405 +- 0.229)', 1.176410 with lines lw 1 dt 3 lc rgb '#ff7f0e' notitle, 1.634443 with lines lw 1 dt 3 lc rgb '#ff7f0e' notitle
