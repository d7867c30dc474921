#!/bin/bash
# Record (h) of issue 22 item 6 (docs/fit.md, "Each term judged on the taus where it
# lives"): seeds 1..N, one line per seed: seed, N's verdict, value, stderr, whether
# |N - 0.3| <= 1.96 stderr, B's verdict and upper bound, the regions left out, the
# adequacy verdict. Run from the repository after `cargo build --release`:
#   N=20 bash bench/regions_study.sh
set -u
G=${G:-$PWD/target/release/gyronoise}
cd "$(mktemp -d)"
for s in $(seq 1 ${N:-20}); do
  $G simulate run --out h$s.txt --output rate --arw 0.3 --bias-instability 1.5 --tau0 0.01 --samples 324000 \
    --sine 40:0.19 --sine 20:5.8 --sine 15:8.8 --sine 15:19.5 --sine 10:23.9 --bandwidth 40 --decimation 10 --lsb 36 --seed $s > /dev/null 2>&1
  $G fit h$s.txt --input rate --unit deg/h --tau0 0.01 --json 2>/dev/null > f$s.json
  python3 -c "
import json,sys
d=json.load(open('f$s.json')); n=d['terms']['arw_deg_per_sqrt_h']; b=d['terms']['bias_instability_deg_per_h']
x=d.get('excluded_regions')
print($s, n['verdict'], round(n['value'],4), round(n['stderr'],4), abs(n['value']-0.3)<=1.96*n['stderr'], b['verdict'], round(b.get('upper_95') or -1,2), [ (r['tau_from_s'],r['tau_to_s']) for r in x['regions']] if x else None, d['model_adequacy']['verdict'])
"
  rm -f h$s.txt
done
