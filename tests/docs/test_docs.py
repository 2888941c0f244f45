"""The documentation's code blocks run, so that a renamed command, option, file or function
fails here instead of drifting in the prose.

Every fenced ``sh``, ``python`` and ``toml`` block of ``README.md``, ``docs/*.md`` and
``harness/README.md`` either runs or carries, on the line above its fence,
``<!-- not run: <reason> -->``. The blocks of one page run in order in a working directory of
their own that looks like the repository (its top-level entries linked, ``scenarios/`` a
directory of links), so that what a block writes (``--output c.csv``, an unzipped archive)
stays out of the checkout and the next block of the page sees it, as a reader following the
page would:

- ``sh``: ``bash -euo pipefail`` with the harness binary's directory first on ``PATH``;
- ``python``: run with ``python -c``, as a notebook cell runs: with no script file, Dask's
  worker processes re-import nothing (a script run by path needs a main guard, and standard
  input cannot be re-imported at all);
- ``toml``: a system file written into ``scenarios/`` (where the README's paths point from)
  and loaded with ``fsic_cosim.load``, which parses it, loads its FMUs and resolves every name.

Relative links of the same pages must point at files that exist.

Run by ``cargo xtask test`` after the package is installed, with ``FSIC_HARNESS`` and
``FSIC_FMU_DIR`` set.
"""

from __future__ import annotations

import dataclasses
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "harness" / "README.md"]
CHECKED = {"sh": "sh", "bash": "sh", "shell": "sh", "python": "python", "py": "python",
           "toml": "toml"}
FENCE = re.compile(r"^```(\S*)")
MARKER = re.compile(r"^<!--\s*not run:(.*?)-->\s*$")
LINK = re.compile(r"\]\(([^)\s]+)\)")
TIMEOUT = 300


@dataclasses.dataclass
class Block:
    page: pathlib.Path
    line: int
    kind: str
    text: str
    not_run: str | None

    def __str__(self) -> str:
        return f"{shown(self.page)}:{self.line} ({self.kind})"


def shown(page: pathlib.Path) -> str:
    return str(page.relative_to(ROOT)) if page.is_relative_to(ROOT) else str(page)


def blocks(page: pathlib.Path) -> list[Block]:
    """The fenced blocks of ``page`` in the checked languages, with their markers."""
    lines = page.read_text(encoding="utf-8").split("\n")
    found = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        start = i
        i += 1
        while i < len(lines) and not lines[i].startswith("```"):
            i += 1
        if i == len(lines):
            raise AssertionError(f"{shown(page)}:{start + 1}: unclosed code block")
        lang = m.group(1).lower()
        if lang in CHECKED:
            above = next((lines[j] for j in range(start - 1, -1, -1) if lines[j].strip()), "")
            marker = MARKER.match(above.strip())
            found.append(Block(page, start + 1, CHECKED[lang], "\n".join(lines[start + 1:i]) + "\n",
                               marker.group(1).strip() if marker else None))
        i += 1
    return found


def mirror(into: pathlib.Path) -> pathlib.Path:
    """A working directory that reads like the repository: each top-level entry linked, and
    ``scenarios/`` a real directory of links, where the TOML blocks are written."""
    for entry in ROOT.iterdir():
        if entry.name in {".git", "scenarios"}:
            continue
        (into / entry.name).symlink_to(entry)
    (into / "scenarios").mkdir()
    for scenario in (ROOT / "scenarios").iterdir():
        (into / "scenarios" / scenario.name).symlink_to(scenario)
    return into


def harness_dir() -> pathlib.Path:
    configured = os.environ.get("FSIC_HARNESS")
    path = pathlib.Path(configured) if configured else ROOT / "target" / "release" / "harness"
    if not path.is_file():
        pytest.fail(f"the harness binary {path} is missing (set FSIC_HARNESS)", pytrace=False)
    return path.resolve().parent


def run_block(block: Block, work: pathlib.Path, n: int) -> None:
    env = dict(os.environ)
    env["PATH"] = f"{harness_dir()}{os.pathsep}{env.get('PATH', '')}"
    if block.kind == "sh":
        cmd, stdin = ["bash", "-euo", "pipefail", "-c", block.text], None
    elif block.kind == "python":
        cmd, stdin = [sys.executable, "-c", block.text], None
    else:
        system = work / "scenarios" / f"doc-block-{n}.toml"
        system.write_text(block.text, encoding="utf-8")
        code = "import sys, fsic_cosim as fc\nfc.load(sys.argv[1])\n"
        cmd, stdin = [sys.executable, "-c", code, str(system)], None
    done = subprocess.run(cmd, cwd=work, env=env, input=stdin, capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert done.returncode == 0, (
        f"{block} exited with {done.returncode}\n--- block:\n{block.text}"
        f"--- stdout:\n{done.stdout[-4000:]}\n--- stderr:\n{done.stderr[-4000:]}")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_blocks_of_a_page_run_in_order(page: pathlib.Path, tmp_path: pathlib.Path) -> None:
    work = mirror(tmp_path)
    ran = 0
    for n, block in enumerate(blocks(page)):
        if block.not_run is not None:
            continue
        run_block(block, work, n)
        ran += 1
    print(f"{page.relative_to(ROOT)}: {ran} blocks run")


def test_every_block_not_run_says_why() -> None:
    unexplained = [str(b) for p in PAGES for b in blocks(p) if b.not_run == ""]
    assert not unexplained, f"blocks marked not run without a reason: {unexplained}"


def test_the_pages_have_blocks_that_run() -> None:
    # A marker put on every block, or a fence the parser no longer sees, would make the page
    # tests above pass on nothing.
    run = [b for p in PAGES for b in blocks(p) if b.not_run is None]
    kinds = {b.kind for b in run}
    assert kinds == {"sh", "python", "toml"}, kinds
    assert len(run) >= 8, [str(b) for b in run]


def test_a_block_that_fails_fails_its_page(tmp_path: pathlib.Path) -> None:
    page = tmp_path / "page.md"
    page.write_text("```sh\nharness no-such-command\n```\n", encoding="utf-8")
    (block,) = blocks(page)
    work = tmp_path / "work"
    work.mkdir()
    with pytest.raises(AssertionError, match="exited with 2"):
        run_block(block, mirror(work), 0)


def test_markers_are_read_from_the_line_above_the_fence(tmp_path: pathlib.Path) -> None:
    page = tmp_path / "page.md"
    page.write_text("<!-- not run: starts a server -->\n```sh\ndask scheduler\n```\n\n"
                    "<!-- not run: -->\n\n```python\nprint()\n```\n\n```toml\n```\n"
                    "```rust\nfn main() {}\n```\n", encoding="utf-8")
    found = [(b.line, b.kind, b.not_run) for b in blocks(page)]
    assert found == [(2, "sh", "starts a server"), (8, "python", ""), (12, "toml", None)]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_point_at_files(page: pathlib.Path) -> None:
    text = page.read_text(encoding="utf-8")
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    broken = []
    for target in LINK.findall(text):
        if re.match(r"^(https?:|mailto:|#)", target):
            continue
        path = target.split("#", 1)[0]
        if not (page.parent / path).exists():
            broken.append(target)
    assert not broken, f"{page.relative_to(ROOT)} links to missing files: {broken}"
