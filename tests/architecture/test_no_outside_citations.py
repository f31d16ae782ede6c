"""No file in src/ cites a document outside the repository or an issue number.

A maintainer cannot follow a "SPEC section", "DESIGN.md", "STYLE.md", "facts a.0" or
"issue 12": the facts the code rests on are written in our own words in docs/ (for example
docs/reference-model.md) and docstrings point there. The search is the one a reviewer runs,
`grep -rnE "SPEC|DESIGN\\.md|STYLE\\.md|facts [a-d]\\.[0-9]|issue [0-9]+" src`.

The only lines let through are the first comment lines of two shipped missions: a run's
identity holds the sha256 of its mission file's bytes, so editing them would part every
journal already written (and every committed design record) from its run. They are listed
line by line, so any other hit, or an edit of these lines, fails.
"""

from __future__ import annotations

from pathlib import Path
import re

from support.repository import ROOT

CITATION = re.compile(r'SPEC|DESIGN\.md|STYLE\.md|facts [a-d]\.[0-9]|issue [0-9]+')
"""The reviewer's grep pattern (extended regular expression, case-sensitive)."""
SOURCES = ROOT / 'src'
SKIPPED_FOLDERS = frozenset({'__pycache__', '.pytest_cache', '.hypothesis', '.mypy_cache'})
KEPT_FOR_JOURNAL_IDENTITY = frozenset({
    ('src/maple_sim/maple_sim/missions/aggregation.yaml',
     "# AGGREGATION in the papers' layout (SPEC section 2; facts section f, before commit "
     '147fa28):'),
    ('src/maple_sim/maple_sim/missions/foraging.yaml',
     '# FORAGING (SPEC section 2; facts section f): fetch items from two black sources and '
     'deliver'),
})
"""(file, line) pairs whose bytes are part of journal identities (see the module docstring)."""


def source_files(root: Path) -> list[Path]:
    """Every file under `root` outside caches, in sorted order."""
    return [path for path in sorted(root.rglob('*'))
            if path.is_file() and not SKIPPED_FOLDERS.intersection(path.relative_to(root).parts)]


def citations(root: Path, base: Path) -> list[tuple[str, int, str]]:
    """Return (file relative to `base`, line number, line) of each citing line under `root`."""
    hits = []
    for path in source_files(root):
        try:
            text = path.read_text(encoding='utf-8')
        except UnicodeDecodeError:
            continue  # a binary file holds no docstring or comment
        for number, line in enumerate(text.splitlines(), start=1):
            if CITATION.search(line):
                hits.append((path.relative_to(base).as_posix(), number, line))
    return hits


def test_src_cites_no_outside_document_or_issue() -> None:
    hits = [f'{name}:{number}: {line.strip()}' for name, number, line in citations(SOURCES, ROOT)
            if (name, line) not in KEPT_FOR_JOURNAL_IDENTITY]
    assert not hits, 'outside citations in src/:\n' + '\n'.join(hits)


def test_kept_lines_are_still_there() -> None:
    """The exemptions name lines that exist; a stale one would let a new hit hide behind it."""
    found = {(name, line) for name, _, line in citations(SOURCES, ROOT)}
    assert KEPT_FOR_JOURNAL_IDENTITY <= found


def test_the_search_finds_each_kind_of_citation(tmp_path: Path) -> None:
    """The pattern catches every form the rule names, and passes our own pointers to docs/."""
    (tmp_path / 'cited.py').write_text(
        '"""As SPEC section 4 says."""\n# see DESIGN.md\n# see STYLE.md\n# facts b.2\n'
        '# fixed in issue 17\n', encoding='utf-8')
    (tmp_path / 'clean.py').write_text(
        '"""The rules are in docs/reference-model.md, "The race"."""\n# facts section\n',
        encoding='utf-8')
    assert [(name, number) for name, number, _ in citations(tmp_path, tmp_path)] == [
        ('cited.py', 1), ('cited.py', 2), ('cited.py', 3), ('cited.py', 4), ('cited.py', 5)]
