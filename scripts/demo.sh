#!/usr/bin/env bash
# make demo: create the demo session with the simulator when it is absent, then run the main job on it:
# the GUI when a display exists, the batch pipeline with a printed summary otherwise.
set -euo pipefail
build=${1:-build}
demo=${2:-demo-data/campus-loop}
# campus-loop: the scene the tracker handles well (0.30 % ATE at 640x512, 60 s). building-corridor is the
# known failure of issue 4 (docs/tracking.md).
cli="$build/app/thermomap-cli"
gui="$build/app/thermomap"
shared="$(cd "$(dirname "$0")/.." && pwd)/../shared/data"

if "$cli" simulate --list-scenes >/dev/null 2>&1; then
  if [ ! -f "$demo/session.yaml" ]; then
    echo "demo: simulating the demo session into $demo (campus-loop, 60 s)"
    mkdir -p "$(dirname "$demo")"
    "$cli" simulate --scene campus-loop --duration 60 --seed 1 --out "$demo"
  fi
  target="$demo"
else
  # Until the simulator exists the demo shows a real recording.
  target="$shared/velodyne/mrpt_vlp16_gps.pcap"
fi

if [ -n "${DISPLAY:-}" ] && [ -x "$gui" ]; then
  exec "$gui" "$target"
fi
if "$cli" run --help >/dev/null 2>&1 && [ -d "$target" ]; then
  exec "$cli" run "$target" --out "$build/demo-result"
fi
exec "$cli" info "$target"
