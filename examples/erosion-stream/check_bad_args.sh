#!/usr/bin/env bash
# Malformed deck variables must end the erosion-stream deck with its own error line and exit
# status 1, before any atom is made. usage: check_bad_args.sh (PDEM_BUILD_DIR set as for pdem-lmp)
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
out=$(mktemp -d)
status=0
while read -r name value expected; do
  "$here/../../tools/pdem-lmp" -in "$here/in.erosion_stream" -var "$name" "$value" -var outdir "$out" \
    -log none -echo none > "$out/screen" 2>&1
  rc=$?
  if [ "$rc" -ne 1 ] || ! grep -q "ERROR: erosion-stream: .*$expected" "$out/screen" || grep -q "Created .* atoms" "$out/screen"; then
    echo "-var $name $value: FAIL (exit $rc)"; tail -n 3 "$out/screen"; status=1
  else
    echo "-var $name $value: PASS ($(grep -o 'ERROR: erosion-stream: .*' "$out/screen"))"
  fi
done <<'CASES'
angle 0 angle
angle 120 angle
speed 0 speed
count 0 count
every 0 every
dspread 1 dspread
diam 0.0008 spacing
patch 0.05 patch
lofted -0.001 lofted
CASES
rm -rf "$out"
exit $status
