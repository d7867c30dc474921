#!/usr/bin/env bash
# Whole-process time of `gyronoise allan --taus all` on N rate samples in each output
# format (table, CSV, JSON), best of REPS runs, and each format's ratio to the table.
#
#     bench/formats.sh            # N = 1e5, REPS = 5
#     N=1e6 REPS=3 bench/formats.sh
set -euo pipefail
cd "$(dirname "$0")/.."
N=${N:-1e5}
REPS=${REPS:-5}
cargo build --release --quiet -p gyronoise-cli
bin=target/release/gyronoise
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
python3 - "$N" "$dir/rate.txt" <<'PY'
import random, sys
n = int(float(sys.argv[1]))
rng = random.Random(20261216)
with open(sys.argv[2], "w") as f:
    f.write("\n".join(repr(rng.gauss(0.0, 1.0)) for _ in range(n)))
    f.write("\n")
PY
best() {
    local b=999999
    for _ in $(seq "$REPS"); do
        local t0 t1
        t0=$(date +%s.%N)
        "$bin" allan "$dir/rate.txt" --tau0 1 --taus all "$@" > /dev/null
        t1=$(date +%s.%N)
        b=$(python3 -c "print(min($b, $t1 - $t0))")
    done
    echo "$b"
}
echo "# allan --taus all, N = $N, best of $REPS; load: $(cut -d' ' -f1-3 /proc/loadavg)"
table=$(best)
csv=$(best --csv)
json=$(best --json)
printf '%-6s %8s %8s\n' format seconds ratio
for f in table csv json; do
    t=${!f}
    printf '%-6s %8.3f %8.2f\n' "$f" "$t" "$(python3 -c "print($t / $table)")"
done
