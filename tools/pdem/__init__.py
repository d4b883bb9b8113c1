"""Shared code of the PDEM tools and example scripts (tools/*.py, examples/*/compare.py).

Modules:
  logs       LAMMPS log.lammps: thermo tables, loop times, timing breakdown, bond and memory
             lines, a deck's own 'tag: key value ...' lines, logs of runs continued from restarts
  runner     run tools/pdem-lmp (-np, -var, -log) and get the parsed log, or a RunError that
             quotes the log's last lines
  snapshots  the HDF5 files of fix pdem/damage: list, select, read and write snapshots
  lattice    the simple cubic lattice of PD points: spacing, layers, 26-neighbour flood fill
  cone       the cone-crack measurement of tools/pdem_cone_crack.py (and its pictures)
  extent     the damaged-zone measurement of tools/pdem_damage_extent.py (and its pictures)
  cases      measurements of example decks that more than one script needs
  decks      deck text shared by the benchmark scripts

logs, runner, cases and decks import only the standard library, so scripts that run under a bare
python3 (examples/wave-bar/summarize.py, tools/pdem_profile.py) can use them; the others need
numpy (and h5py or matplotlib inside the functions that read files or draw).

Scripts in tools/ import the package directly (their folder is on sys.path); scripts in
examples/<name>/ add the repository's tools/ folder to sys.path first. See doc/tools-package.md.
"""
