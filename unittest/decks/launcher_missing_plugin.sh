#!/usr/bin/env bash
# The launcher must stop at once, with a clear message, when a deck names a plugin file that
# cannot be opened (LAMMPS itself would only log a line and fail later on an unknown style).
set -u
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf 'plugin load %s/no-such-plugin.so\nunits si\n' "$tmp" > "$tmp/in.deck"
out=$("$src/tools/pdem-lmp" -in "$tmp/in.deck" 2>&1)
rc=$?
echo "$out"
[ $rc -ne 0 ] || { echo "FAIL: launcher returned 0 for a missing plugin"; exit 1; }
grep -q "cannot open plugin file" <<<"$out" || { echo "FAIL: no clear message"; exit 1; }
echo "PASS"
