#!/bin/sh
# Cost of the noise-model fit against the octave Allan pass of the same file (issue 11
# item 6: at most 10x on 1e7 samples): runs the fit_speed example (read + OAVAR octave,
# against read + OAVAR octave + fit with the defaults, best of REPS, one process; see
# crates/gyronoise/examples/fit_speed.rs) and prints the machine's load with it. At 1e7
# samples the bootstrap is over its work limit, so the default fit's errors are the
# analytic ones; METHOD=bootstrap|analytic|independent forces a method.
#
#   bench/fit_speed.sh                 # N = 1e7, REPS = 3
#   N=1e6 METHOD=analytic bench/fit_speed.sh
set -eu
N=${N:-1e7}
REPS=${REPS:-3}
METHOD=${METHOD:-}
cd "$(dirname "$0")/.."
cargo build --release -q -p gyronoise --example fit_speed
echo "# $(uptime)"
target/release/examples/fit_speed "$N" "$REPS" $METHOD
echo "# $(uptime)"
