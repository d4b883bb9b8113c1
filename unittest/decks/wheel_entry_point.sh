#!/usr/bin/env bash
# The stock wheel's plain `lmp` loads PDEM through the tools package's lammps.plugins entry point
# (tools/pdem/plugin_path.py): a PDEM deck with no `plugin load` line runs on 1 and 2 ranks with
# LAMMPS_PLUGIN_PATH unset; pointed at a build folder without the plugin, the same deck stops at
# its pair style, with the entry point's note on stderr (so the plugin did come through it).
# Exit 77 (skipped) where the venv lacks the tools package: tools/pdem-setup installs it.
set -euo pipefail
root=$1
venv=$2
build=$3
python=$venv/bin/python
if ! "$python" - <<'PY'
import sys
from importlib.metadata import entry_points
sys.exit(0 if any(e.name == "pdem" for e in entry_points(group="lammps.plugins")) else 1)
PY
then
  echo "SKIPPED: the tools package is not installed in $venv (tools/pdem-setup installs it)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/in.block" <<'DECK'
units           si
atom_style      peri
atom_modify     map array
boundary        f f f
lattice         sc 0.001
region          box block 0 6 0 6 0 6
create_box      1 box
create_atoms    1 box
set             type 1 volume 1e-9
set             type 1 mass 2.2e-6
velocity        all create 1e12 4242 dist gaussian units box
pair_style      pdem/pmb 0.0030001
pair_coeff      1 1 E 22.35e9 rho 2200 s0 5e-4
fix             nve all nve
run             20
DECK
cd "$tmp"
for np in 1 2; do
  if [ "$np" = 1 ]; then cmd=("$venv/bin/lmp"); else cmd=("$venv/bin/mpirun" -np 2 "$venv/bin/lmp"); fi
  env -u LAMMPS_PLUGIN_PATH PDEM_BUILD_DIR="$build" "${cmd[@]}" -in in.block -log none > "out$np.txt" 2>&1 ||
    { tail -20 "out$np.txt"; echo "plain lmp on $np rank(s) did not run the PDEM deck"; exit 1; }
  grep -q "Loop time of .* on $np procs for 20 steps" "out$np.txt" ||
    { tail -20 "out$np.txt"; echo "no 20-step run on $np rank(s)"; exit 1; }
done
mkdir empty
if env -u LAMMPS_PLUGIN_PATH PDEM_BUILD_DIR="$tmp/empty" "$venv/bin/lmp" -in in.block -log none > none.txt 2>&1; then
  echo "the deck ran without the plugin folder: the entry point was not what loaded PDEM"; exit 1
fi
grep -q "Unrecognized pair style 'pdem/pmb'" none.txt || { tail -5 none.txt; echo "no unknown-style error"; exit 1; }
grep -q "pdem: no pdemplugin.so in $tmp/empty" none.txt || { tail -5 none.txt; echo "no note from the entry point"; exit 1; }
echo "plain lmp loads PDEM through the lammps.plugins entry point, on 1 and 2 ranks"
