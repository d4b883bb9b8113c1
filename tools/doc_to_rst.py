#!/usr/bin/env python3
"""Write the style pages of doc/ as reStructuredText in the LAMMPS manual's manner, to drop into a
LAMMPS documentation build (its doc/src folder) or read with any RST tool.

Each doc/<kind>_<name>.md page (the layout test_doc_pages.py checks) becomes <kind>_<name>.rst:
an `.. index::` line, the title as "<kind> <name> command", the LAMMPS section markers (double quotes),
command blocks as `.. code-block:: LAMMPS`, pipe tables as list-tables, `code` as ``code``, links
to other pages as :doc: references and others as external links. Standard library only.

usage: tools/doc_to_rst.py [--out DIR]   (default: build/doc-rst)
"""
import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STYLE_PAGE = re.compile(r"^(pair|fix|compute)_.+\.md$")


def links(text):
    """Markdown links to RST, also those whose text runs over a line break: pages to :doc:,
    others external."""
    def link(m):
        label, target = m.group(1), m.group(2)
        if target.endswith(".md") and "/" not in target:
            return f":doc:`{label} <{target[:-3]}>`"
        return f"`{label} <{target}>`_"
    return re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", link, text)


def inline(text):
    """Markdown inline code to RST literals."""
    return re.sub(r"`([^`]+)`", r"``\1``", text)


def table(rows):
    """A pipe table (header, separator, body) as a list-table."""
    cells = [[c.strip() for c in r.strip().strip("|").split("|")] for r in rows]
    header, body = cells[0], cells[2:]
    lines = [".. list-table::", "   :header-rows: 1", ""]
    for row in [header] + body:
        row = row + [""] * (len(header) - len(row))
        lines.append("   * - " + row[0])
        lines.extend("     - " + c for c in row[1:len(header)])
    return lines + [""]


def convert(md, kind, name):
    lines = links(inline(md)).splitlines()
    out = [f".. index:: {kind} {name}", ""]
    title = f"{kind} {name} command" if kind != "fix" or not name.isupper() else f"fix {name} (internal)"
    out += [title, "=" * len(title), ""]
    i = 0
    if lines and lines[0].startswith("# "):
        i = 1
    while i < len(lines):
        line = lines[i]
        if line.startswith("## ") or line.startswith("### "):
            head = line.lstrip("#").strip()
            out += [head, ('"' if line.startswith("## ") else "^") * len(head), ""]
            i += 1
        elif line.startswith("    ") and (not out or out[-1] == ""):
            block = []
            while i < len(lines) and (lines[i].startswith("    ") or lines[i] == ""):
                block.append(lines[i])
                i += 1
            while block and block[-1] == "":
                block.pop()
            out += [".. code-block:: LAMMPS", ""] + ["   " + b[4:] if b else "" for b in block] + [""]
        elif line.startswith("|") and i + 1 < len(lines) and re.match(r"^\|[-| :]+\|$", lines[i + 1].strip()):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(lines[i])
                i += 1
            out += table(rows)
        else:
            out.append(line)
            i += 1
    return "\n".join(out).rstrip() + "\n"


def style_of(page):
    kind, rest = page.stem.split("_", 1)
    text = page.read_text()
    first = text.splitlines()[0] if text else ""
    m = re.match(rf"# {kind} (\S+)", first)
    return kind, (m.group(1) if m else rest.replace("_", "/"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "build" / "doc-rst"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    pages = sorted(p for p in (ROOT / "doc").glob("*.md") if STYLE_PAGE.match(p.name))
    for page in pages:
        kind, name = style_of(page)
        (out / (page.stem + ".rst")).write_text(convert(page.read_text(), kind, name))
    print(f"doc_to_rst: {len(pages)} pages written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
