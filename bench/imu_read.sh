#!/bin/sh
# Read speed and peak memory of the IMU bag readers (issue 13): writes a bag of N
# sensor_msgs/Imu messages at 400 Hz per storage with the crate's own writers, then
# reads it in a fresh process. A 24 h, 400 Hz bag is N = 3.456e7 (about 11 GB as MCAP);
# by default a scaled-down N = 2e6 (1.4 h) is measured and the 24 h figures follow by
# proportion (the readers stream: time is linear in N, memory is 56 bytes per message).
#
#   bench/imu_read.sh              # N = 2e6, every storage
#   N=3.456e7 KINDS=mcap bench/imu_read.sh
#   BENCH_TMP=/big/disk bench/imu_read.sh
set -eu
N=${N:-2e6}
KINDS=${KINDS:-"mcap ros1 ros1-lz4 ros1-bz2 db3"}
cd "$(dirname "$0")/.."
cargo build --release -q -p gyronoise-imu --example bag_bench
BIN=target/release/examples/bag_bench
TMP=$(mktemp -d "${BENCH_TMP:-${TMPDIR:-/tmp}}/imu_bench.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
echo "# $(uptime)"
echo "# N = $N messages at 400 Hz"
for k in $KINDS; do
    case $k in
        mcap) p=$TMP/b.mcap ;;
        db3) p=$TMP/bag_db3 ;;
        *) p=$TMP/$k.bag ;;
    esac
    $BIN write "$k" "$p" "$N"
    sync
    # Drop nothing from the page cache (no root): the numbers are warm-cache reads.
    printf '%-9s ' "$k"
    $BIN read "$p"
    rm -rf "$p"
done
