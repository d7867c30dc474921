#!/usr/bin/env bash
# The speed guard (issue #23), run by .ci/run: ratios of two runs timed in one go,
# alternating, median of REPS, never absolute times, so that a loaded machine slows both
# sides alike. Fails (exit 1) when a ratio passes its bound below; each bound is the
# ratio measured on this 2-core shared machine plus its spread over repeated guard runs
# under load (docs/performance.md, "The guard": the measurements the bounds come from).
#
#     bench/guard.sh               # REPS = 7, about 20 s
#     REPS=11 bench/guard.sh
#
# The ratios:
#   default_vs_keep   `allan FILE --taus octave` (outlier screen on, the default) against
#                     `--outliers keep` (no screen: the bare kernel), whole process, 1e7 f64
#   json_vs_table     `allan --taus all --json` against the table, 1e5 samples
#   csv_vs_table      the same with `--csv`
#   screen_vs_allan   outliers::detect against the octave OAVAR pass, in process, 1e7
#   streamed_vs_whole streamed `--taus all` with intervals against the whole curve
#                     computed then annotated, in process, 1e5
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${REPS:-7}
N=${N:-1e7}
N_ALL=${N_ALL:-1e5}

# The bounds (see the header).
declare -A BOUND=(
    [default_vs_keep]=1.25
    [json_vs_table]=1.3
    [csv_vs_table]=1.4
    [screen_vs_allan]=0.21
    [streamed_vs_whole]=1.4
)

cargo build --locked --release --quiet -p gyronoise-cli
cargo build --locked --release --quiet -p gyronoise --example guard
# The cargo target dir, as cargo resolves it (CI: target/; a shared one via the env).
target=${CARGO_TARGET_DIR:-target}
bin=$target/release/gyronoise
guard=$target/release/examples/guard
dir=$(mktemp -d "${BENCH_TMP:-${TMPDIR:-/tmp}}/guard.XXXXXX")
trap 'rm -rf "$dir"' EXIT
"$guard" write "$dir/big.f64" "$N"
"$guard" write "$dir/all.f64" "$N_ALL"

now() { date +%s%N; }
median() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
# Median wall times of two commands run alternately; prints "a b".
alternate() {
    local -n A=$1 B=$2
    local ta=() tb=() t0
    for _ in $(seq "$REPS"); do
        t0=$(now); "${A[@]}" > /dev/null; ta+=($(( $(now) - t0 )))
        t0=$(now); "${B[@]}" > /dev/null; tb+=($(( $(now) - t0 )))
    done
    echo "$(printf '%s\n' "${ta[@]}" | median) $(printf '%s\n' "${tb[@]}" | median)"
}

declare -A RATIO
echo "# bench/guard.sh: $(uptime) on $(nproc) cores; N=$N, N_ALL=$N_ALL, REPS=$REPS"
octave=("$bin" allan "$dir/big.f64" --format f64 --tau0 1 --taus octave --json)
keep=("${octave[@]}" --outliers keep)
read -r a b < <(alternate octave keep)
RATIO[default_vs_keep]=$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.3f", a / b}')
echo "allan octave: default $((a / 1000000)) ms, --outliers keep $((b / 1000000)) ms"

table=("$bin" allan "$dir/all.f64" --format f64 --tau0 1 --taus all)
json=("${table[@]}" --json)
csv=("${table[@]}" --csv)
read -r a b < <(alternate json table)
RATIO[json_vs_table]=$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.3f", a / b}')
echo "allan --taus all: --json $((a / 1000000)) ms, table $((b / 1000000)) ms"
read -r a b < <(alternate csv table)
RATIO[csv_vs_table]=$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.3f", a / b}')
echo "allan --taus all: --csv $((a / 1000000)) ms, table $((b / 1000000)) ms"

while IFS='=' read -r k v; do
    case $k in
        screen_vs_allan | streamed_vs_whole) RATIO[$k]=$v ;;
        *) echo "$k: $v s" ;;
    esac
done < <("$guard" ratios "$N" "$N_ALL" "$REPS")

fail=0
printf '%-18s %8s %8s  %s\n' ratio measured bound verdict
for k in default_vs_keep json_vs_table csv_vs_table screen_vs_allan streamed_vs_whole; do
    v=${RATIO[$k]}
    if awk -v v="$v" -v b="${BOUND[$k]}" 'BEGIN {exit !(v <= b)}'; then
        verdict=ok
    else
        verdict=FAIL
        fail=1
    fi
    printf '%-18s %8s %8s  %s\n' "$k" "$v" "${BOUND[$k]}" "$verdict"
done
echo "# at end: $(uptime)"
if [ "$fail" -ne 0 ]; then
    echo "bench/guard.sh: a ratio passed its bound: the default path got slower than its yardstick" >&2
    exit 1
fi
