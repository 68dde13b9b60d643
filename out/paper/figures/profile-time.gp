set terminal svg size 720,440 noenhanced font "sans-serif,12" background "#ffffff"
set encoding utf8
set output "profile-time.svg"
set title "Performance profile: wall time"
set xlabel "τ  (wall time / fastest verified solution, log scale)"
set ylabel "fraction of instances with ratio ≤ τ"
set grid lc rgb "#e0e0e0"
set key below Left reverse samplen 3 height 1
set xrange [1:67.89395]
set yrange [0:1.05]
set logscale x
$c0 << EOD
1 0.1428571
1.352017 0.2857143
3.262854 0.4285714
11.53013 0.5714286
11.85042 0.7142857
17.67762 0.8571429
18.25421 1
67.89395 1
EOD
$c1 << EOD
1 0.2857143
1.201606 0.4285714
1.585333 0.5714286
1.770184 0.7142857
3.05281 0.8571429
4.964625 1
67.89395 1
EOD
$c2 << EOD
1 0
7.087981 0.1428571
7.660071 0.2857143
8.689541 0.4285714
10.31477 0.5714286
14.52519 0.7142857
15.98732 0.8571429
17.15951 1
67.89395 1
EOD
$c3 << EOD
1 0.1428571
2.578539 0.2857143
2.742385 0.4285714
2.777887 0.5714286
3.684194 0.7142857
5.492176 0.8571429
6.289879 1
67.89395 1
EOD
$c4 << EOD
1 0.2857143
1.193527 0.4285714
1.302213 0.5714286
1.816329 0.7142857
1.944972 0.8571429
2.024032 1
67.89395 1
EOD
$c5 << EOD
1 0.1428571
1.073034 0.2857143
1.23161 0.4285714
1.319896 0.5714286
1.824896 0.7142857
1.899948 0.8571429
2.184617 1
67.89395 1
EOD
$c6 << EOD
1 0
23.72459 0.1428571
29.32508 0.2857143
29.66611 0.4285714
30.78308 0.5714286
39.62365 0.7142857
40.72949 0.8571429
45.26263 1
67.89395 1
EOD
plot $c0 using 1:2 with steps lw 2.5 dt 1 lc rgb "#1f77b4" title "baseline:min-turn", \
     $c1 using 1:2 with steps lw 2 dt 2 lc rgb "#d62728" title "baseline:nearest", \
     $c2 using 1:2 with steps lw 2.5 dt 3 lc rgb "#2ca02c" title "baseline:random", \
     $c3 using 1:2 with steps lw 2 dt 4 lc rgb "#ff7f0e" title "baseline:shortest-path", \
     $c4 using 1:2 with steps lw 2.5 dt 1 lc rgb "#9467bd" title "fixed-order reference:paper-bonmin", \
     $c5 using 1:2 with steps lw 2 dt 2 lc rgb "#8c564b" title "fixed-order reference:paper-multistart", \
     $c6 using 1:2 with steps lw 2.5 dt 3 lc rgb "#e377c2" title "multistart"
