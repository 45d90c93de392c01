#!/usr/bin/env bash
# Extrinsic calibration accuracy over simulated calibration-board recordings (docs/calibration.md).
#   scripts/calib-sweep.sh [BUILD_DIR] [SEEDS] [OUT_DIR]
# Builds calib_sweep in BUILD_DIR (default build), runs SEEDS seeds (default 100) with the setting
# (20 board poses, 1.0 x 0.8 m board, corner noise 0.3 px, range noise 2 cm), writes OUT_DIR/calib-sweep.csv
# (one line per seed) and OUT_DIR/calib-sweep.md (the table), and prints the table.
set -euo pipefail
BUILD_DIR=${1:-build}
SEEDS=${2:-100}
OUT_DIR=${3:-$BUILD_DIR/calib-sweep}
mkdir -p "$OUT_DIR"
nice cmake --build "$BUILD_DIR" --target calib_sweep -j2 >/dev/null
BIN=$(find "$BUILD_DIR" -name calib_sweep -type f -perm -u+x | head -n1)
[ -n "$BIN" ] || { echo "calib_sweep not built in $BUILD_DIR (needs core/sim)" >&2; exit 1; }
"$BIN" --seeds "$SEEDS" --views 20 --corner-noise 0.3 --range-noise 0.02 --markdown "$OUT_DIR/calib-sweep.md" \
  > "$OUT_DIR/calib-sweep.csv"
cat "$OUT_DIR/calib-sweep.md"
echo "per-seed results: $OUT_DIR/calib-sweep.csv"
