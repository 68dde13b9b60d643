set terminal svg size 720,440 noenhanced font "sans-serif,12" background "#ffffff"
set encoding utf8
set output "profile-energy.svg"
set title "Performance profile: energy"
set xlabel "τ  (energy / best known energy, log scale)"
set ylabel "fraction of instances with ratio ≤ τ"
set grid lc rgb "#e0e0e0"
set key below Left reverse samplen 3 height 1
set xrange [1:110.0429]
set yrange [0:1.05]
set logscale x
$c0 << EOD
1 0.1428571
1.053584 0.2857143
1.07543 0.4285714
1.131212 0.5714286
1.146988 0.7142857
1.151548 0.8571429
1.53037 1
110.0429 1
EOD
$c1 << EOD
1 0
1.115899 0.1428571
3.454752 0.2857143
3.669633 0.4285714
7.044529 0.5714286
8.255256 0.7142857
9.2087 0.8571429
9.294112 1
110.0429 1
EOD
$c2 << EOD
1 0
11.94953 0.1428571
15.10174 0.2857143
24.26408 0.4285714
38.78893 0.5714286
39.35275 0.7142857
66.31056 0.8571429
73.3619 1
110.0429 1
EOD
$c3 << EOD
1 0.1428571
1.106378 0.2857143
1.371101 0.4285714
1.436817 0.5714286
1.752362 0.7142857
1.852211 0.8571429
3.293657 1
110.0429 1
EOD
$c4 << EOD
1 0.5714286
1.161451 0.7142857
1.715531 0.8571429
9.698791 1
110.0429 1
EOD
$c5 << EOD
1 0.4285714
1.034335 0.5714286
1.161451 0.7142857
1.715531 0.8571429
6.746371 1
110.0429 1
EOD
$c6 << EOD
1 0.8571429
1.014276 1
110.0429 1
EOD
plot $c0 using 1:2 with steps lw 2.5 dt 1 lc rgb "#1f77b4" title "baseline:min-turn", \
     $c1 using 1:2 with steps lw 2 dt 2 lc rgb "#d62728" title "baseline:nearest", \
     $c2 using 1:2 with steps lw 2.5 dt 3 lc rgb "#2ca02c" title "baseline:random", \
     $c3 using 1:2 with steps lw 2 dt 4 lc rgb "#ff7f0e" title "baseline:shortest-path", \
     $c4 using 1:2 with steps lw 2.5 dt 1 lc rgb "#9467bd" title "fixed-order reference:paper-bonmin", \
     $c5 using 1:2 with steps lw 2 dt 2 lc rgb "#8c564b" title "fixed-order reference:paper-multistart", \
     $c6 using 1:2 with steps lw 2.5 dt 3 lc rgb "#e377c2" title "multistart"
