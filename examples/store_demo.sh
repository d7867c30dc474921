#!/bin/sh
# Builds a results store from the shipped data and prints gyro 1's trend:
#   - the paper's gyro 1 table (examples/gyro1-table1.csv: campaigns 2008-04, 2009-02 and
#     2010-02, a1 per run) as the early campaigns;
#   - the simulated sweep (examples/sweep/manifest.toml, raw counts analysed here) as a
#     later campaign of the same gyro.
# Usage: examples/store_demo.sh [STORE_FILE]   (default: a fresh file in a temporary folder)
# GYRONOISE names the binary (default: gyronoise on PATH); GYRONOISE_FIT_FLAGS adds fit
# flags to the manifest's analysis (the test passes --uncertainty independent for speed).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
gyronoise=${GYRONOISE:-gyronoise}
store=${1:-$(mktemp -d)/gyro1-store.sqlite}
serial=RLG-1

# The table names no gyro and no dates: the flags supply them (one date per campaign).
"$gyronoise" store --store "$store" add "$here/gyro1-table1.csv" --gyro "$serial" \
    --date 2008-04=2008-04-15 --date 2009-02=2009-02-15 --date 2010-02=2010-02-10 \
    --note "paper, Table 1"
# The simulated sweep, analysed from its raw counts, as a campaign of December 2026.
# shellcheck disable=SC2086
"$gyronoise" store --store "$store" add "$here/sweep/manifest.toml" --gyro "$serial" \
    --date 2026-12-01 --note "simulated sweep" ${GYRONOISE_FIT_FLAGS:-}
# Adding the same input again changes nothing, and says so.
"$gyronoise" store --store "$store" add "$here/gyro1-table1.csv" --gyro "$serial" \
    --date 2008-04=2008-04-15 --date 2009-02=2009-02-15 --date 2010-02=2010-02-10
echo
"$gyronoise" store --store "$store" trend --gyro "$serial"
echo
"$gyronoise" store --store "$store" check
