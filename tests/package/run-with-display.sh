#!/usr/bin/env bash
# Runs a GUI test on the current X display, or on a private Xvfb when there is none (real xcb, Mesa
# llvmpipe for OpenGL), so `ctest` works the same with and without `make test`'s xvfb-run.
set -euo pipefail
if [ -n "${DISPLAY:-}" ]; then
  exec "$@"
fi
exec xvfb-run -a -s "-screen 0 1600x1000x24" "$@"
