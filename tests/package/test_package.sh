#!/usr/bin/env bash
# test_package.sh BUILD_DIR SOURCE_DIR VERSION
# Builds thermomap_VERSION_amd64.deb with CPack, unpacks it with dpkg -x into a temporary root and checks it
# as a crew's IT would: the files where Debian puts them, AppStream and desktop entry valid, lintian without
# errors, and the unpacked programs working with the source tree hidden (a private mount namespace with an
# empty tmpfs over SOURCE_DIR): --version, simulate --list-scenes, a short simulate + run with loop closing
# (the vocabulary comes from the package), and the GUI under X with --screenshot.
set -euo pipefail
build=$1 src=$2 version=$3
if ! command -v dpkg-deb >/dev/null; then
  echo "SKIPPED: dpkg-deb is missing (not a Debian system): the package cannot be built or unpacked"
  exit 77
fi
fail() { echo "FAIL: $*" >&2; exit 1; }
tmp=$(mktemp -d /tmp/thermomap_test_package.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

(cd "$build" && cpack -G DEB -B "$tmp/out" >"$tmp/cpack.log" 2>&1) || { cat "$tmp/cpack.log"; fail "cpack"; }
deb="$tmp/out/thermomap_${version}_amd64.deb"
[ -f "$deb" ] || fail "no $deb (cpack wrote: $(ls "$tmp/out"))"
echo "package: $(basename "$deb"), $(stat -c %s "$deb") bytes"
dpkg-deb -f "$deb" Depends | grep -q "libqt5widgets5" || fail "Depends (from dpkg-shlibdeps) lacks Qt: $(dpkg-deb -f "$deb" Depends)"
root="$tmp/root"
dpkg -x "$deb" "$root"
for f in usr/bin/thermomap usr/bin/thermomap-cli usr/share/applications/thermomap.desktop \
         usr/share/icons/hicolor/scalable/apps/thermomap.svg usr/share/metainfo/org.thermomap.ThermoMap.metainfo.xml \
         usr/share/mime/packages/thermomap.xml usr/share/man/man1/thermomap.1.gz usr/share/man/man1/thermomap-cli.1.gz \
         usr/share/thermomap/resources/vocabulary/thermal_orb_k10d4.tmvoc usr/share/thermomap/resources/scenes/campus-loop.yaml \
         usr/share/doc/thermomap/copyright usr/share/doc/thermomap/changelog.gz; do
  [ -e "$root/$f" ] || fail "missing /$f in the package"
done
grep -q '<glob pattern="\*.tmdb"/>' "$root/usr/share/mime/packages/thermomap.xml" || fail "MIME type for *.tmdb"
grep -q "application/x-thermomap-map" "$root/usr/share/applications/thermomap.desktop" || fail "desktop MimeType"

appstreamcli validate --no-net "$root/usr/share/metainfo/org.thermomap.ThermoMap.metainfo.xml" || fail "appstreamcli validate"
desktop-file-validate "$root/usr/share/applications/thermomap.desktop" || fail "desktop-file-validate"
if command -v lintian >/dev/null; then
  lintian --tag-display-limit 0 "$deb" >"$tmp/lintian.log" 2>&1 || true
  cat "$tmp/lintian.log" | grep -v "root privileges" || true
  if grep -q "^E:" "$tmp/lintian.log"; then fail "lintian errors"; fi
else
  echo "note: lintian not installed, not run"
fi

# The programs, from the unpacked root, with the source tree hidden when a private mount namespace is
# possible (root, as CI runs); otherwise the source tree stays but --version must still name the package's
# resources.
work="$tmp/work"
mkdir -p "$work"
cat >"$tmp/inside.sh" <<INSIDE
set -euo pipefail
cd "$work"
bin="$root/usr/bin"
[ ! -e "$src/resources/scenes" ] || [ "\${HIDDEN:-0}" = 0 ] || { echo "source tree still visible"; exit 1; }
"\$bin/thermomap-cli" --version > version.txt
grep -q "^thermomap-cli $version (git " version.txt
grep -qx "resources: $root/usr/share/thermomap/resources" version.txt
"\$bin/thermomap-cli" simulate --list-scenes > scenes.txt
grep -qx campus-loop scenes.txt
"\$bin/thermomap-cli" simulate --scene campus-loop --duration 2 --fast --out sim > sim.log
"\$bin/thermomap-cli" run sim --out result --json > report.json
grep -q '"loop_closure": *true' report.json
"\$bin/thermomap" sim --size 1000x700 --screenshot shot.png --screenshot-delay 1500 > gui.log 2>&1
INSIDE
if unshare --mount --propagation private true 2>/dev/null; then
  HIDDEN=1 unshare --mount --propagation private bash -c "mount -t tmpfs none '$src' && bash '$tmp/inside.sh'" ||
    { cat "$work"/*.log "$work"/*.txt 2>/dev/null | tail -30; fail "the unpacked programs (source tree hidden)"; }
  echo "ran the unpacked programs with $src hidden (empty tmpfs in a private mount namespace)"
else
  bash "$tmp/inside.sh" || { cat "$work"/*.log 2>/dev/null | tail -30; fail "the unpacked programs"; }
  echo "note: no private mount namespace here: ran with the source tree present; --version named the package's resources"
fi
python3 - "$work/shot.png" <<'PY'
import struct, sys
d = open(sys.argv[1], "rb").read()
assert d[:8] == b"\x89PNG\r\n\x1a\n", "screenshot is not a PNG"
w, h = struct.unpack(">II", d[16:24])
assert w >= 900 and h >= 600, (w, h)
print("GUI screenshot", w, "x", h, len(d), "bytes")
PY
echo "PASS"
