#!/usr/bin/env python3
"""Every style the plugin registers has a doc page in the LAMMPS manual's layout.

For each style in src/plugin/pdem_plugin.cpp's table, doc/<kind>_<name>.md must exist (pdem/output
shares the page of its first name, fix pdem/damage) and hold the LAMMPS sections in their order:
Syntax, Examples, Description, the kind's info section, Restrictions, Related commands, Default
(other sections may stand between them; internal fixes, which decks never name, have no
Examples). Every section is non-empty, and every relative link in Related commands names a file
that exists. Standard library only.
"""
import re
import sys
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "doc"

INFO = {
    "pair": "Mixing, shift, table, tail correction, restart, rRESPA info",
    "fix": "Restart, fix_modify, output, run start/stop, minimize info",
    "compute": "Output info",
}
# Styles that share another's page (an alias).
SAME_PAGE = {("fix", "pdem/output"): ("fix", "pdem/damage")}


def registered_styles():
    text = (ROOT / "src" / "plugin" / "pdem_plugin.cpp").read_text()
    return re.findall(r'\{"(pair|fix|compute)", "([^"]+)"', text)


def page_of(kind, name):
    kind, name = SAME_PAGE.get((kind, name), (kind, name))
    return DOC / f"{kind}_{name.lower().replace('/', '_')}.md"


def sections(text):
    """(title, body) of every '## ' section, in order."""
    parts = re.split(r"^## +(.+?)\s*$", text, flags=re.M)
    return [(parts[k].strip(), parts[k + 1]) for k in range(1, len(parts), 2)]


def required(kind, name):
    internal = name.isupper()    # PDEM/BONDS, PDEM/CONTACTS
    return ["Syntax"] + ([] if internal else ["Examples"]) + ["Description", INFO[kind], "Restrictions",
                                                             "Related commands", "Default"]


def layout_problems(text, kind, name):
    """What a page of style `kind name` lacks of the LAMMPS layout (empty if nothing)."""
    found = sections(text)
    titles = [t for t, _ in found]
    want = required(kind, name)
    missing = [t for t in want if t not in titles]
    if missing:
        return [f"no section '## {t}'" for t in missing] + [f"(has {titles})"]
    problems = []
    positions = [titles.index(t) for t in want]
    if positions != sorted(positions):
        problems.append(f"sections out of the LAMMPS order {want}")
    problems += [f"section '{t}' is empty" for t, body in found if t in want and not body.strip()]
    return problems


class DocPages(unittest.TestCase):
    def test_the_table_lists_styles(self):
        self.assertGreaterEqual(len(registered_styles()), 10, "the plugin's style table was not found")

    def test_every_style_has_a_page_in_the_lammps_layout(self):
        for kind, name in registered_styles():
            with self.subTest(style=f"{kind} {name}"):
                page = page_of(kind, name)
                self.assertTrue(page.exists(), f"no page {page.relative_to(ROOT)}")
                self.assertEqual(layout_problems(page.read_text(), kind, name), [], page.name)

    def test_related_commands_link_to_pages_that_exist(self):
        for kind, name in registered_styles():
            page = page_of(kind, name)
            if not page.exists():
                continue    # reported above
            body = dict(sections(page.read_text())).get("Related commands", "")
            links = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", body)
            with self.subTest(page=page.name):
                for link in links:
                    if re.match(r"[a-z]+://", link):
                        continue
                    self.assertTrue((page.parent / link).exists(), f"{page.name}: Related commands link {link} is broken")

    def test_the_check_finds_what_a_page_lacks(self):
        good = "\n".join(f"## {t}\n\ntext\n" for t in required("fix", "pdem/x"))
        self.assertEqual(layout_problems(good, "fix", "pdem/x"), [])
        swapped = good.replace("## Examples", "## TMP").replace("## Description", "## Examples").replace("## TMP", "## Description")
        self.assertTrue(any("order" in p for p in layout_problems(swapped, "fix", "pdem/x")))
        self.assertTrue(layout_problems(good.replace("## Default\n\ntext", "## Default\n\n"), "fix", "pdem/x"))
        self.assertTrue(layout_problems(good.replace("## Related commands", "## See also"), "fix", "pdem/x"))


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False).result.wasSuccessful() else 1)
