"""Run decks through tools/pdem-lmp, the launcher that loads the plugin. Standard library only.

    res = run(deck, np=2, variables={"steps": 200}, log=out / "log.lammps")
    res.log.last_table(), res.log.step_cost(), res.wall_s

A run that exits non-zero raises RunError, whose message names the command and quotes the last
lines of the log (or of the screen output) and of stderr, where LAMMPS and the launcher say why.
"""
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

from .logs import Log

ROOT = Path(__file__).resolve().parents[2]
LAUNCHER = ROOT / "tools" / "pdem-lmp"
TAIL_LINES = 20


class RunError(RuntimeError):
    """A run that failed, or whose log lacks what the caller needs."""


def tail(text, lines=TAIL_LINES):
    return "\n".join(text.rstrip().splitlines()[-lines:])


def command(deck, np=1, variables=(), log=None, screen=None, args=()):
    """The launcher's command line. np > 1 runs under the build's mpiexec; log None is -log none
    (the log text is then the screen output); variables: a dict or (name, value) pairs."""
    cmd = [str(LAUNCHER)] + (["-np", str(np)] if np > 1 else []) + \
          ["-in", str(deck), "-log", str(log) if log is not None else "none"]
    if screen is not None:
        cmd += ["-screen", screen]
    items = variables.items() if isinstance(variables, dict) else variables
    for name, value in items:
        cmd += ["-var", str(name), str(value)]
    return cmd + [str(a) for a in args]


class Result:
    """A finished run: its command, exit status, screen output, stderr, wall time and log."""

    def __init__(self, cmd, proc, log_text, wall_s):
        self.command = cmd
        self.returncode = proc.returncode
        self.stdout = proc.stdout
        self.stderr = proc.stderr
        self.wall_s = wall_s
        self.log = Log(log_text)

    def error(self, what="failed"):
        """A RunError naming the command and quoting the ends of the log and stderr."""
        parts = [tail(out) for out in (self.log.text or self.stdout, self.stderr) if out.strip()]
        return RunError(f"{' '.join(self.command)} {what} (exit {self.returncode}):\n" + "\n".join(parts))

    def step_cost(self):
        """The log's step_cost(); RunError when no run took steps."""
        cost = self.log.step_cost()
        if cost is None:
            raise self.error("printed no run that took steps")
        return cost


def run(deck=None, np=1, variables=(), log=None, screen=None, args=(), text=None, cwd=None, scratch=False,
        env=None, timeout=None, check=True):
    """Run a deck file (`deck`) or deck text (`text`, written to in.deck in a temporary folder).
    The working folder is `cwd`, else with `scratch` or `text` a temporary folder (removed after
    the run, with what the deck wrote there), else this process's. env: variables added to
    os.environ. check: raise RunError when the exit status is not 0."""
    with tempfile.TemporaryDirectory(prefix="pdem-run-") as tmp:
        if text is not None:
            deck = Path(tmp) / "in.deck"
            deck.write_text(text)
        if cwd is None and (scratch or text is not None):
            cwd = tmp
        cmd = command(deck, np, variables, log, screen, args)
        start = time.monotonic()
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                              env={**os.environ, **(env or {})})
        wall = time.monotonic() - start
        log_path = Path(cwd or ".", log) if log is not None else None
        log_text = log_path.read_text() if log_path is not None and log_path.exists() else \
            (proc.stdout if log is None else "")
    result = Result(cmd, proc, log_text, wall)
    if check and result.returncode != 0:
        raise result.error()
    return result


def describe_machine():
    """CPU model, core count and kernel, for the pages that quote timings."""
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"
