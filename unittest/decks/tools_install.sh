#!/usr/bin/env bash
# `pip install -e tools/` into a fresh venv (pip fetches the build backend, setuptools, from PyPI) gives
# the console commands; pdem-profile (standard library only) answers --help with its usage, and the
# installed package is the repository's.
set -euo pipefail
root=$1
python=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install --quiet --no-deps -e "$root/tools" > "$tmp/pip.log" 2>&1 ||
  { cat "$tmp/pip.log"; exit 1; }
for cmd in pdem-cone pdem-sections pdem-extent pdem-sweep pdem-profile pdem-timestep-study pdem-accuracy-cost; do
  test -x "$tmp/venv/bin/$cmd" || { echo "missing console command $cmd"; exit 1; }
done
"$tmp/venv/bin/pdem-profile" --help | grep -q "usage:" || { echo "pdem-profile --help printed no usage"; exit 1; }
where=$("$tmp/venv/bin/python" -c "import pdem, pathlib; print(pathlib.Path(pdem.__file__).resolve().parent)")
test "$where" = "$(cd "$root/tools/pdem" && pwd -P)" || { echo "pdem imported from $where"; exit 1; }
echo "tools install: 7 console commands, package from $where"
