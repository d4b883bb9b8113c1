"""Where the PDEM plugin lies, for the stock LAMMPS wheel's `lmp` launcher.

The wheel's `lmp` calls every Python entry point of group `lammps.plugins` before it starts
LAMMPS and puts the folders they return on LAMMPS_PLUGIN_PATH, whose `*plugin.so` files LAMMPS
loads at start-up. tools/pyproject.toml registers plugin_folder() there, so in a venv where the
tools are installed (`pip install -e tools/`, which tools/pdem-setup does in .venv) a plain
`lmp -in deck` or `mpirun -np 2 lmp -in deck` runs PDEM decks with no `plugin load` line and
without tools/pdem-lmp. Standard library only: the launcher imports it on every start.
"""
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def build_folder():
    """The build folder tools/pdem-lmp uses: $PDEM_BUILD_DIR, else the repository's build/."""
    return Path(os.environ.get("PDEM_BUILD_DIR") or ROOT / "build")


def plugin_folder():
    """The folder that holds pdemplugin.so (the build's pdem-host.env names it), as a string.

    A missing plugin is said on stderr, and the folder is returned all the same: LAMMPS then
    starts without PDEM, and a deck using its styles stops with LAMMPS's "Unrecognized" error.
    """
    build = build_folder()
    folder = build
    env = build / "pdem-host.env"
    if env.is_file():
        for line in env.read_text().splitlines():
            if line.startswith("PDEM_PLUGIN_DIR="):
                folder = Path(line.split("=", 1)[1].strip().strip("'\""))
    if not (folder / "pdemplugin.so").is_file():
        print(f"pdem: no pdemplugin.so in {folder} (build it with tools/pdem-setup build); "
              "LAMMPS starts without the PDEM styles", file=sys.stderr)
    return str(folder)
