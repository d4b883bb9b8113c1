#!/usr/bin/env bash
# The restart variables of the two full-size decks: a malformed value ends the deck with its own
# error line and exit status 1, before any atom is made.
set -u
src=$1
status=0
for deck in brittle-cylinder/in.brittle_cylinder laminated-plate/in.laminated_plate; do
  name=$(basename "$deck")
  while IFS='|' read -r var value message; do
    out=$("$src/tools/pdem-lmp" -in "$src/examples/$deck" -var "$var" "$value" -log none -echo none 2>&1)
    rc=$?
    if [ $rc -eq 1 ] && grep -qF "$name: $message" <<<"$out" && ! grep -q 'Created .* atoms' <<<"$out"; then
      echo "PASS: $deck -var $var $value: $message"
    else
      echo "FAIL: $deck -var $var $value (exit $rc):"; echo "$out" | tail -n 3
      status=1
    fi
  done <<'CASES'
from|c|from must be none, a or b, got c
restart_every|-5|restart_every must be 0 (no restart files) or N > 0 steps, got -5
CASES
done
exit $status
