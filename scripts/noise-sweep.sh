#!/bin/bash
# ATE against NETD x LiDAR range noise (issue 4), tunnel-horseshoe, fast, 30 s, seed 1, no loop closure.
# usage: SCENE=tunnel-horseshoe scripts/noise-sweep.sh   (run from an empty work folder; B= the CLI)
B=${B:-$(cd "$(dirname "$0")/.." && pwd)/build/app/thermomap-cli}
SCENE=${SCENE:-tunnel-horseshoe}
for netd in 0.025 0.05 0.1; do for rn in 0.01 0.02 0.04; do
  d=s_${SCENE}_${netd}_${rn}
  printf 'camera:\n  netd_k: %s\nlidar:\n  range_noise_m: %s\n' $netd $rn > $d.yaml
  [ -f $d/session.yaml ] || nice $B simulate --scene $SCENE --duration 30 --fast --seed 1 --config $d.yaml --out $d --quiet >/dev/null 2>&1
  $B run $d --out r_$d --no-loop --json --quiet > r_$d.json 2>/dev/null
  python3 -c "import json;r=json.load(open('r_$d.json'));print('$SCENE netd=$netd lidar=$rn ate%%=%.3f lost=%d kf=%d'%(r['ate_percent'],r['lost_frames'],r['keyframes']))"
done; done
