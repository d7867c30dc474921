#!/bin/sh
# The results store's speed (issue 14):
#   1. what the store adds to an import: `gyronoise store add MANIFEST` against
#      `gyronoise sweep MANIFEST` (the same analysis without the store), interleaved, REPS
#      times each, medians; target: under 5 %.
#   2. `gyronoise store trend` over a store of 1 000 campaigns of one gyro (whole process:
#      start, open, query, print), REPS_TREND times, median and slowest; target: < 100 ms.
# Usage: bench/store.sh   (REPS=5 REPS_TREND=20 by default; BENCH_TMP for the scratch folder)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
reps=${REPS:-5}
reps_trend=${REPS_TREND:-20}
tmp=${BENCH_TMP:-$(mktemp -d)}
trap 'rm -rf "$tmp"' EXIT
(cd "$root" && cargo build --release -q -p gyronoise-cli)
g="$root/target/release/gyronoise"
manifest="$root/examples/sweep/manifest.toml"
echo "machine: $(nproc) cores; load before: $(uptime | sed 's/.*load average: //')"

now() { date +%s.%N; }
median() { sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

: > "$tmp/sweep.t"
: > "$tmp/add.t"
i=0
while [ "$i" -lt "$reps" ]; do
    i=$((i + 1))
    t0=$(now); "$g" sweep "$manifest" --json > /dev/null; t1=$(now)
    echo "$t1 - $t0" | bc -l >> "$tmp/sweep.t"
    # A fresh store each time: the full write (schema, WAL, 5 runs with curves and terms).
    t0=$(now); "$g" store --store "$tmp/add$i.sqlite" add "$manifest" --gyro B1 --date 2026-12-01 > /dev/null; t1=$(now)
    echo "$t1 - $t0" | bc -l >> "$tmp/add.t"
done
s=$(median < "$tmp/sweep.t")
a=$(median < "$tmp/add.t")
printf 'import: sweep (analysis only) %.3f s, store add (analysis + store) %.3f s, median of %d: store adds %+.2f %% (target < 5 %%)\n' \
    "$s" "$a" "$reps" "$(echo "($a - $s) / $s * 100" | bc -l)"

# 1 000 campaigns of one gyro, three runs each, dated across 27 years, in 10 imports.
db="$tmp/trend.sqlite"
k=0
while [ "$k" -lt 10 ]; do
    awk -v k="$k" 'BEGIN {
        print "campaign,current_ma,intensity,a1"
        for (c = 0; c < 100; c++) {
            n = k * 100 + c
            printf "c%04d,0.35,0.2189,%.4f\nc%04d,0.6,0.4426,%.4f\nc%04d,1.0,0.6808,%.4f\n", n, 14 + 3.8 / 0.2189 + n * 1e-4, n, 14 + 3.8 / 0.4426, n, 14 + 3.8 / 0.6808 - n * 1e-4
        }
    }' > "$tmp/t$k.csv"
    dates=$(awk -v k="$k" 'BEGIN { for (c = 0; c < 100; c++) { n = k * 100 + c; printf " --date c%04d=%04d-%02d-%02d", n, 2000 + int(n / 37), 1 + n % 12, 1 + n % 28 } }')
    # shellcheck disable=SC2086
    "$g" store --store "$db" add "$tmp/t$k.csv" --gyro T1 $dates > /dev/null
    k=$((k + 1))
done
n=$("$g" store --store "$db" trend --gyro T1 --csv | tail -n +2 | wc -l)
: > "$tmp/trend.t"
i=0
while [ "$i" -lt "$reps_trend" ]; do
    i=$((i + 1))
    t0=$(now); "$g" store --store "$db" trend --gyro T1 --json > /dev/null; t1=$(now)
    echo "($t1 - $t0) * 1000" | bc -l >> "$tmp/trend.t"
done
printf 'trend over %d campaigns (whole process, --json): median %.1f ms, slowest %.1f ms of %d (target < 100 ms)\n' \
    "$n" "$(median < "$tmp/trend.t")" "$(sort -n "$tmp/trend.t" | tail -1)" "$reps_trend"
echo "load after: $(uptime | sed 's/.*load average: //')"
