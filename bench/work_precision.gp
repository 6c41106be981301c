# Work-precision figure of docs/performance.md: gnuplot bench/work_precision.gp (from the repository root).
set terminal pngcairo size 1000,420 enhanced font ",10"
set output "docs/figures/work_precision.png"
set multiplot layout 1,2 title "Work-precision, paper scenario, dissipative law, 30 s (labels: rtol = atol)"
set logscale xy
set grid
set key top right
set xlabel "time per run [ms]"
set ylabel "reference impact-time error vs (15) [s]"
set format y "10^{%T}"
plot "bench/data/work_precision.dat" using (strcol(1) eq "adams" ? $3 : 1/0):5 with linespoints pt 7 lw 2 title "Adams", \
     "" using (strcol(1) eq "bdf" ? $3 : 1/0):5 with linespoints pt 5 lw 2 title "BDF", \
     "" using (strcol(1) eq "affine" ? $3 : 1/0):5 with points pt 9 ps 2 title "affine (exact flow)", \
     "" using 3:5:(strcol(2)) with labels offset 0,1 font ",8" notitle
set ylabel "plant impact-time error vs rtol = 1e-13 [s]"
plot "bench/data/work_precision.dat" using (strcol(1) eq "adams" ? $3 : 1/0):6 with linespoints pt 7 lw 2 title "Adams", \
     "" using (strcol(1) eq "bdf" ? $3 : 1/0):6 with linespoints pt 5 lw 2 title "BDF", \
     "" using (strcol(1) eq "affine" ? $3 : 1/0):6 with points pt 9 ps 2 title "affine (bounded by the reference run)", \
     "" using 3:($6 == $6 ? $6 : 1/0):(strcol(2)) with labels offset 0,1 font ",8" notitle
unset multiplot
