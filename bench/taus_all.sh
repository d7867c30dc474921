#!/usr/bin/env bash
# Wall time and peak memory (max RSS, GNU time) of `gyronoise allan --taus all` on N rate
# samples, against the size of the angle array (N + 1 doubles) the estimator works on;
# issue 12 bounds the peak at about twice that array plus the process's baseline.
#
#     bench/taus_all.sh              # N = 1e6 and 1e7
#     NS="1e5 1e6" bench/taus_all.sh
set -euo pipefail
cd "$(dirname "$0")/.."
NS=${NS:-"1e6 1e7"}
cargo build --release --quiet -p gyronoise-cli
bin=target/release/gyronoise
dir=$(mktemp -d "${BENCH_TMP:-${TMPDIR:-/tmp}}/taus_all.XXXXXX")
trap 'rm -rf "$dir"' EXIT
echo "# load: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores"
printf '%-6s %10s %12s %14s %10s\n' N wall_s max_rss_MB angle_array_MB rss/array
for n in $NS; do
    # Binary f64 input: the read itself adds nothing to hold but the samples.
    python3 - "$n" "$dir/rate.f64" <<'PY'
import random, struct, sys
n = int(float(sys.argv[1]))
rng = random.Random(20261217)
with open(sys.argv[2], "wb") as f:
    for k in range(0, n, 1 << 16):
        m = min(1 << 16, n - k)
        f.write(struct.pack("<%dd" % m, *(rng.gauss(0.0, 1.0) for _ in range(m))))
PY
    /usr/bin/time -f '%e %M' -o "$dir/time" \
        "$bin" allan "$dir/rate.f64" --format f64 --tau0 1 --taus all > /dev/null
    read -r wall rss_kb < "$dir/time"
    python3 -c "
n = int(float('$n')); rss = $rss_kb / 1024; arr = (n + 1) * 8 / 2**20
print('%-6s %10.2f %12.1f %14.1f %10.2f' % ('$n', $wall, rss, arr, rss / arr))"
done
