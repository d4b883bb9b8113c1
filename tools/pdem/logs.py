"""LAMMPS logs (log.lammps, or the screen output of a run with -log none): thermo tables, loop
times, the timing breakdown, the bond and memory lines, and a deck's own 'tag: key value ...'
lines. Standard library only.

A thermo table starts at a header line whose first word is 'Step' and ends at the run's
'Loop time of ...' line; its rows are the lines with as many words as the header that all read
as numbers (warnings and other lines in between are passed over). A log cut short ends with an
incomplete table.
"""
import math
import re
from collections import namedtuple
from pathlib import Path

Loop = namedtuple("Loop", "seconds procs steps atoms")

LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)
MEMORY = re.compile(r"Per MPI rank memory allocation \(min/avg/max\) = \S+ \| \S+ \| (\S+) Mbytes")
BONDS = re.compile(r"built (\d+) bonds(?:.* = ([0-9.]+) bytes per bond)?")
SECTION = re.compile(r"^(\w+)\s+\|\s+([0-9.eE+-]+)\s+\|\s+([0-9.eE+-]+)\s+\|\s+([0-9.eE+-]+)\s+\|", re.M)
OTHER = re.compile(r"^Other\s+\|\s+\|\s+([0-9.eE+-]+)", re.M)


class ThermoTable:
    """One run's thermo output: column names and rows (tuples of floats)."""

    def __init__(self, columns):
        self.columns = list(columns)
        self.rows = []
        self.complete = False       # True once the run's 'Loop time' line was seen

    def __len__(self):
        return len(self.rows)

    def has(self, *names):
        return all(n in self.columns for n in names)

    def select(self, *names):
        """The rows as tuples of the named columns."""
        idx = [self.columns.index(n) for n in names]
        return [tuple(r[k] for k in idx) for r in self.rows]

    def column(self, name):
        k = self.columns.index(name)
        return [r[k] for r in self.rows]

    def dicts(self):
        return [dict(zip(self.columns, r)) for r in self.rows]


def thermo_tables(text, header=("Step",)):
    """Every thermo table of the log text, in order."""
    header = list(header)
    tables, table = [], None
    for line in text.splitlines():
        words = line.split()
        if words[:len(header)] == header:
            table = ThermoTable(words)
            tables.append(table)
        elif table is None:
            continue
        elif words[:1] == ["Loop"]:
            table.complete = True
            table = None
        elif len(words) == len(table.columns):
            try:
                table.rows.append(tuple(float(w) for w in words))
            except ValueError:
                pass
    return tables


def sections(block):
    """LAMMPS's timing breakdown in `block` (the text after a 'Loop time' line): section name ->
    (min, avg, max) seconds; 'Other' has only an average (min and max are nan)."""
    out = {m.group(1): (float(m.group(2)), float(m.group(3)), float(m.group(4))) for m in SECTION.finditer(block)}
    other = OTHER.search(block)
    if other:
        out["Other"] = (math.nan, float(other.group(1)), math.nan)
    return out


def tagged_values(text, tag):
    """The words after `tag` on the last line that starts with it (a deck's own print, e.g.
    'brittle-cylinder: speed 160 dx 0.0005 ...'), read as key value pairs; values that read as
    numbers become floats. None when no line starts with the tag."""
    found = None
    for line in text.splitlines():
        if line.startswith(tag):
            found = line
    if found is None:
        return None
    words = found[len(tag):].split()
    return {k: _number(v) for k, v in zip(words[0::2], words[1::2])}


def _number(word):
    try:
        return float(word)
    except ValueError:
        return word


class Log:
    """A LAMMPS log's text with its parsed parts."""

    def __init__(self, text, path=None):
        self.text = text
        self.path = path
        self._tables = None

    @classmethod
    def read(cls, path):
        return cls(Path(path).read_text(), path)

    def tables(self):
        if self._tables is None:
            self._tables = thermo_tables(self.text)
        return self._tables

    def last_table(self):
        """The last thermo table (complete or not), or None."""
        tables = self.tables()
        return tables[-1] if tables else None

    def rows(self, *columns):
        """Rows (tuples of `columns`) of every table that has those columns, run after run."""
        return [r for t in self.tables() if t.has(*columns) for r in t.select(*columns)]

    def dicts(self):
        """Every row of every table, as dicts keyed by the column names."""
        return [d for t in self.tables() for d in t.dicts()]

    def loop_spans(self):
        """(Loop, start, end) of every run: its 'Loop time' line's offset in the text and the
        offset of the next one (or the end of the text)."""
        found = list(LOOP.finditer(self.text))
        ends = [m.start() for m in found[1:]] + [len(self.text)]
        return [(Loop(float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))), m.start(), end)
                for m, end in zip(found, ends)]

    def loops(self):
        return [span[0] for span in self.loop_spans()]

    def bonds(self):
        """(bonds, bytes per bond) of pdem/pmb's first 'built N bonds' line; None where absent."""
        m = BONDS.search(self.text)
        if not m:
            return None, None
        return int(m.group(1)), (float(m.group(2)) if m.group(2) else None)

    def memory_mb(self):
        """The largest rank's memory (MB) of each run's 'Per MPI rank memory allocation' line."""
        return [float(v) for v in MEMORY.findall(self.text)]

    def tagged(self, tag):
        return tagged_values(self.text, tag)

    def step_cost(self):
        """Cost figures of the last run that took steps, or None: seconds per step (all of it and
        in Pair), its steps, atoms and ranks, and the log's bonds, bytes per bond, and memory of
        the largest rank in the last run (MB)."""
        spans = [s for s in self.loop_spans() if s[0].steps > 0]
        if not spans:
            return None
        loop, start, end = spans[-1]
        pair = sections(self.text[start:end]).get("Pair")
        bonds, per_bond = self.bonds()
        memory = self.memory_mb()
        return {"step_s": loop.seconds / loop.steps, "pair_s": pair[1] / loop.steps if pair else math.nan,
                "steps": loop.steps, "atoms": loop.atoms, "procs": loop.procs, "bonds": bonds,
                "bytes_per_bond": per_bond, "mem_mb": memory[-1] if memory else math.nan}


def continuation_logs(log):
    """A run's log and the logs of its continuations from restart files: LOG, LOG.2, LOG.3, ...
    (as far as they go without a gap)."""
    log = Path(log)
    logs, n = [log], 2
    while log.with_name(f"{log.name}.{n}").exists():
        logs.append(log.with_name(f"{log.name}.{n}"))
        n += 1
    return logs


def continued_rows(log, columns):
    """Thermo rows (tuples of `columns`, the first one ordering them, e.g. Time) of a run and of its
    continuations. A continuation repeats the steps after its restart file: its rows replace the
    earlier logs' rows from its first one on."""
    rows = []
    for part in continuation_logs(log):
        new = Log.read(part).rows(*columns)
        if new:
            rows = [r for r in rows if r[0] < new[0][0]] + new
    return rows
