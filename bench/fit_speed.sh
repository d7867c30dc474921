#!/bin/sh
# Cost of `gyronoise fit` against the octave `gyronoise allan` pass of the same file
# (issue 11 item 6: at most 10x on 1e7 samples). Simulates one record of N rate samples
# (ARW + bias instability + rate random walk, f64, tau0 = 0.01 s) with the tool itself,
# then times each command REPS times in a fresh process (best of REPS, wall clock,
# warm page cache) and prints the ratio. The fit uses its defaults: at 1e7 samples the
# bootstrap is over its work limit and the standard errors come from the analytic
# covariance of the Allan points; UNC=bootstrap|analytic|independent forces a method.
#
#   bench/fit_speed.sh                  # N = 1e7, REPS = 3
#   N=1e6 UNC=analytic bench/fit_speed.sh
#   BENCH_TMP=/big/disk bench/fit_speed.sh
set -eu
N=${N:-1e7}
REPS=${REPS:-3}
UNC=${UNC:-}
cd "$(dirname "$0")/.."
cargo build --release -q -p gyronoise-cli
BIN=target/release/gyronoise
TMP=$(mktemp -d "${BENCH_TMP:-${TMPDIR:-/tmp}}/fit_speed.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
SAMPLES=$(python3 -c "print(int(float('$N')))")
F=$TMP/rate.f64
$BIN simulate run --out "$F" --format f64 --output ideal-rate --arw 0.01 \
    --bias-instability 0.05 --rrw 0.02 --tau0 0.01 --samples "$SAMPLES" --seed 11 >/dev/null
COMMON="--format f64 --tau0 0.01"
best() {
    b=""
    i=0
    while [ "$i" -lt "$REPS" ]; do
        t0=$(date +%s.%N)
        "$@" >/dev/null
        t1=$(date +%s.%N)
        t=$(python3 -c "print($t1 - $t0)")
        b=$(python3 -c "print(min($t, ${b:-1e300}))")
        i=$((i + 1))
    done
    echo "$b"
}
echo "# $(uptime)"
echo "# N = $SAMPLES samples, best of $REPS"
TA=$(best $BIN allan "$F" $COMMON --taus octave)
if [ -n "$UNC" ]; then
    TF=$(best $BIN fit "$F" $COMMON --uncertainty "$UNC")
else
    TF=$(best $BIN fit "$F" $COMMON)
fi
$BIN fit "$F" $COMMON ${UNC:+--uncertainty "$UNC"} --json | python3 -c \
    "import json,sys; d=json.load(sys.stdin); print('# fit uncertainty method:', d.get('uncertainty', {}).get('method'))" || true
printf 'allan_s %.3f\nfit_s %.3f\nratio %.2f\n' "$TA" "$TF" "$(python3 -c "print($TF / $TA)")"
