#!/usr/bin/env bash
# make demo: create the demo session with the simulator when it is absent, then run the main job on it:
# the GUI when a display exists, the batch pipeline with a printed summary otherwise.
#
# A newcomer should see something soon: the full 60 s session takes minutes to simulate on 2 cores, so when
# it is absent and a display exists, a 10 s session is simulated first (about a sixth of the time), the window
# opens on it, and the full session is simulated in the background (progress in DEMO.log); the next
# `make demo` opens the full one. Without a display the full session is simulated with progress lines (they
# show on a terminal and in a log alike), then run.
set -euo pipefail
build=${1:-build}
demo=${2:-demo-data/campus-loop}
# campus-loop: the scene the tracker handles best (docs/tracking.md).
cli="$build/app/thermomap-cli"
gui="$build/app/thermomap"
shared="$(cd "$(dirname "$0")/.." && pwd)/../shared/data"
quick="$demo-10s"
log="$demo.log"

simulate() {  # simulate OUT SECONDS
  mkdir -p "$(dirname "$1")"
  rm -rf "$1.partial"
  "$cli" simulate --scene campus-loop --duration "$2" --seed 1 --out "$1"
}

if ! "$cli" simulate --list-scenes >/dev/null 2>&1; then
  echo "demo: $cli cannot simulate; showing a real recording instead" >&2
  target="$shared/velodyne/mrpt_vlp16_gps.pcap"
elif [ -f "$demo/session.yaml" ]; then
  target="$demo"
elif [ -n "${DISPLAY:-}" ] && [ -x "$gui" ]; then
  if [ ! -f "$quick/session.yaml" ]; then
    echo "demo: simulating a 10 s session first ($quick), so the window opens soon"
    simulate "$quick" 10
  fi
  if ! pgrep -f -- "simulate --scene campus-loop --duration 60 --seed 1 --out $demo\$" >/dev/null 2>&1; then
    echo "demo: simulating the full 60 s session into $demo in the background (progress: $log);"
    echo "      the next \`make demo\` opens it, or File > Open it when the log says 'wrote'"
    (simulate "$demo" 60 >"$log" 2>&1 &)
  fi
  target="$quick"
else
  echo "demo: simulating the demo session into $demo (campus-loop, 60 s, 640x512; a few minutes on 2 cores)"
  simulate "$demo" 60
  target="$demo"
fi

if [ -n "${DISPLAY:-}" ] && [ -x "$gui" ]; then
  exec "$gui" "$target"
fi
if "$cli" run --help >/dev/null 2>&1 && [ -d "$target" ]; then
  exec "$cli" run "$target" --out "$build/demo-result"
fi
exec "$cli" info "$target"
