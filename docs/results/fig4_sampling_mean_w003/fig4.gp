set terminal pngcairo size 800,500 font ',11'
set output 'docs/results/fig4_sampling_mean_w003/fig4.png'
set datafile separator ','
set grid
set xrange [0.5:12.5]
set xtics 1
set xlabel 'latent dimensions n'
set ylabel 'sum of distances [m], iterations 450-500'
set title 'Fig. 4: 12-link arm, PePPcEr (diagonal), mean +- std over 10 seeds'
plot 'docs/results/fig4_sampling_mean_w003/fig4.csv' skip 1 using 1:2:3 with yerrorlines lw 2 pt 7 notitle
