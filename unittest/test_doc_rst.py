#!/usr/bin/env python3
"""tools/doc_to_rst.py writes every style page as reStructuredText in the LAMMPS manual's manner:
an index directive and a titled page, every section of the Markdown page with an underline of its
own length, no Markdown link or fence left over, list-tables whose rows have the header's number
of cells, and command blocks as indented code-block directives. Standard library only.
"""
import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import doc_to_rst  # noqa: E402


class DocToRst(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        subprocess.run([sys.executable, str(ROOT / "tools" / "doc_to_rst.py"), "--out", cls.tmp.name], check=True)
        cls.pages = sorted(p for p in (ROOT / "doc").glob("*.md") if doc_to_rst.STYLE_PAGE.match(p.name))

    def test_every_style_page_is_written(self):
        self.assertGreaterEqual(len(self.pages), 12)
        for page in self.pages:
            self.assertTrue((Path(self.tmp.name) / (page.stem + ".rst")).is_file(), page.name)

    def test_layout(self):
        for page in self.pages:
            with self.subTest(page=page.name):
                md = page.read_text()
                rst = (Path(self.tmp.name) / (page.stem + ".rst")).read_text()
                lines = rst.splitlines()
                kind, name = doc_to_rst.style_of(page)
                self.assertEqual(lines[0], f".. index:: {kind} {name}")
                self.assertEqual(len(lines[3]), len(lines[2]), "title underline")
                self.assertTrue(set(lines[3]) == {"="})
                for title in re.findall(r"^## +(.+?)\s*$", md, flags=re.M):
                    k = lines.index(title)
                    self.assertEqual(lines[k + 1], '"' * len(title), f"section {title}")
                self.assertNotIn("](", rst, "a Markdown link is left")
                self.assertNotIn("```", rst)
                self.assertNotIn(":doc:``", rst, "a link inside a literal")

    def test_tables_and_code_blocks(self):
        for page in self.pages:
            with self.subTest(page=page.name):
                lines = (Path(self.tmp.name) / (page.stem + ".rst")).read_text().splitlines()
                k = 0
                while k < len(lines):
                    if lines[k] == ".. list-table::":
                        rows, k = [], k + 3
                        while k < len(lines) and lines[k].startswith("   "):
                            if lines[k].startswith("   * - "):
                                rows.append(1)
                            elif lines[k].startswith("     - "):
                                rows[-1] += 1
                            k += 1
                        self.assertGreater(len(rows), 1, "a table with a header and a row")
                        self.assertEqual(len(set(rows)), 1, f"cells per row {rows}")
                    elif lines[k] == ".. code-block:: LAMMPS":
                        self.assertEqual(lines[k + 1], "")
                        self.assertTrue(lines[k + 2].startswith("   ") and lines[k + 2].strip(), "code indented")
                        k += 2
                    else:
                        k += 1


if __name__ == "__main__":
    unittest.main()
