"""The code blocks of README.md and docs/*.md run as written, and print what the page says.

Every fenced block tagged ```python, ```py, ```bash, ```sh or ```console is run, one test per block
(named by file and line: `test_block[README.md:46]`), in a scratch directory per page that holds a
copy of examples/ and tests/docs/quick/; blocks untagged (plain ```) or tagged otherwise (toml,
cpp) are not run.

- The python blocks of a page run in one Python process, in page order, so a block sees the names
  of the blocks above it; its statements run one by one, and a traceback names the page's line.
- bash/sh blocks run with `bash -e -o pipefail` (the first failing command fails the block), with
  the `vibrobed` and `python` of this test's interpreter first on PATH; a console block runs its
  `$ ` lines one by one, and the lines under a command, if any, are its expected stdout (compared
  line by line, trailing spaces ignored): use it for output that is the same on every machine.
- Expected values: a python line that ends with a comment of numbers only (`print(s.T0, s.h)  #
  5.5815 7.8764`), or an expression followed by a comment line of numbers only (`s.T0, s.h` then
  `# (5.5815008393, 7.8763741)`), is checked: the numbers the line prints (or the repr of the
  expression's value) must be as many as the comment's and equal to each to its last shown digit.

Markers, HTML comments on the lines right above a block's fence (invisible on the rendered page):

- `<!-- docs-test: skip (reason) -->`: not run (installs, `--full` runs, cluster commands); the
  reason is required and is the skip message (`pytest -ra` lists every skipped block and why).
- `<!-- docs-test: quick (OLD -> NEW; OLD2 -> NEW2) -->`: run with every OLD replaced by NEW, for
  a block that takes long at the sizes shown (e.g. `examples/bed.toml -> examples/bed-quick.toml`,
  or a spec of tests/docs/quick/); each OLD must occur in the block, so a stale marker fails.
- `<!-- docs-test: setup (COMMAND) -->`: a bash command run first (after the same substitutions),
  for a block that reads what an earlier step on the page made (e.g. the table of a sweep).

The whole set is meant to take well under a minute.
"""

from __future__ import annotations

import difflib
import json
import os
import re
import shutil
import subprocess
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
RUN_LANGS = {"python": "python", "py": "python", "bash": "bash", "sh": "bash", "console": "console"}
MARKER = re.compile(r"^\s*<!--\s*docs-test:\s*(?P<body>.*?)\s*-->\s*$")
DIRECTIVE = re.compile(r"^(?P<kind>skip|quick|setup)\s*(?:\((?P<arg>.*)\))?$")
FENCE = re.compile(r"^(?P<indent>\s*)```(?P<lang>[\w+-]*)\s*$")
#: the scratch directory of a page holds copies of these (paths relative to the repository)
SCRATCH_COPIES = ("examples", "tests/docs/quick")
BLOCK_TIMEOUT = 180.0  # seconds; far above what any block takes (a hang fails, it does not block CI)


@dataclass
class Block:
    page: Path
    line: int  # of the opening fence (1-based)
    lang: str  # python, bash or console
    code: str
    markers: list = field(default_factory=list)  # (kind, arg) of the docs-test comments above it

    @property
    def id(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"

    def marker(self, kind: str):
        found = [arg for k, arg in self.markers if k == kind]
        return found[0] if found else None

    def substitutions(self) -> list[tuple[str, str]]:
        arg = self.marker("quick")
        if arg is None:
            return []
        pairs = []
        for part in arg.split(";"):
            old, sep, new = part.partition("->")
            if not sep or not old.strip() or not new.strip():
                raise ValueError(f"{self.id}: quick marker part {part.strip()!r} is not 'OLD -> NEW'")
            pairs.append((old.strip(), new.strip()))
        return pairs

    def runnable_code(self) -> str:
        code = self.code
        for old, new in self.substitutions():
            if old not in code and old not in (self.marker("setup") or ""):
                raise ValueError(f"{self.id}: quick marker replaces {old!r}, which neither the block nor its "
                                 "setup contains")
            code = code.replace(old, new)
        return code


def parse_page(page: Path) -> tuple[list[Block], list[str]]:
    """The runnable blocks of a page, and the problems of its markers (unknown directive, a skip
    without reason, a marker that is not above a block)."""
    lines = page.read_text().splitlines()
    blocks, problems = [], []
    pending: list[tuple[int, str, str]] = []  # markers waiting for their block
    i = 0
    while i < len(lines):
        m = MARKER.match(lines[i])
        if m:
            d = DIRECTIVE.match(m.group("body"))
            if d is None:
                problems.append(f"{page.name}:{i + 1}: unknown docs-test marker {m.group('body')!r} "
                                "(allowed: skip (reason), quick (OLD -> NEW), setup (COMMAND))")
            else:
                if d.group("kind") == "skip" and not (d.group("arg") or "").strip():
                    problems.append(f"{page.name}:{i + 1}: `docs-test: skip` needs a reason: "
                                    "<!-- docs-test: skip (why this block is not run) -->")
                pending.append((i + 1, d.group("kind"), (d.group("arg") or "").strip()))
            i += 1
            continue
        f = FENCE.match(lines[i])
        if f:
            start = i
            j = i + 1
            while j < len(lines) and not re.match(rf"^{f.group('indent')}```\s*$", lines[j]):
                j += 1
            lang = RUN_LANGS.get(f.group("lang").lower())
            body = [ln[len(f.group("indent")):] for ln in lines[i + 1:j]]
            if pending and pending[-1][0] != start:  # markers must sit right above the fence
                problems.append(f"{page.name}:{pending[0][0]}: docs-test marker not directly above a code block")
            if lang is not None:
                blocks.append(Block(page, start + 1, lang, "\n".join(body) + "\n", [(k, a) for _, k, a in pending]))
            elif pending:
                problems.append(f"{page.name}:{pending[0][0]}: docs-test marker above a block that is not run "
                                f"(```{f.group('lang')})")
            pending = []
            i = j + 1
            continue
        if pending and lines[i].strip():
            problems.append(f"{page.name}:{pending[0][0]}: docs-test marker not directly above a code block")
            pending = []
        i += 1
    return blocks, problems


ALL = {page: parse_page(page) for page in PAGES}
BLOCKS = [b for page in PAGES for b in ALL[page][0]]


# ------------------------------------------------------------------------------------ expected values
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.])")


def values_comment(text: str) -> list[str] | None:
    """The numbers of a comment that holds numbers only ('5.5815 0.25082', '(1.0, 2.5, ())'), else None."""
    numbers = NUMBER.findall(text)
    rest = NUMBER.sub("", text)
    if numbers and not re.sub(r"[\s,()\[\]]", "", rest):
        return numbers
    return None


def shown_tolerance(shown: str) -> float:
    """Half a unit of the last digit shown: '5.5815' -> 5e-5, '1.9e-3' -> 5e-5, '42' -> 0.5."""
    mantissa, _, exponent = shown.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (-decimals + (int(exponent) if exponent else 0))


def compare_values(expected: list[str], actual_text: str) -> str | None:
    """None if the numbers in `actual_text` equal `expected` to the shown precision, else why not."""
    actual = NUMBER.findall(actual_text)
    if len(actual) != len(expected):
        return f"shows {len(expected)} number(s) {expected}, the code gives {len(actual)}: {actual_text.strip()!r}"
    for e, a in zip(expected, actual):
        if not abs(float(a) - float(e)) <= shown_tolerance(e) * (1 + 1e-9) + 1e-300:
            return f"shows {e}, the code gives {a} (full output {actual_text.strip()!r})"
    return None


# ------------------------------------------------------------------------------------ a python process
DRIVER = r'''
import ast, contextlib, io, json, sys, traceback
namespace = {"__name__": "__main__"}
real_stdout = sys.stdout
TAG = "\x00docs-test-result "

def run(req):
    path, first, code = req["path"], req["first"], req["code"]
    checks = {int(k): inline for k, inline in req["checks"].items()}  # line -> True: the comment ends a code line
    padded = "\n" * (first - 1) + code           # line numbers are the page's
    out, results = io.StringIO(), []
    try:
        tree = ast.parse(padded, filename=path)
        for stmt in tree.body:
            check = next((ln for ln, inline in checks.items()
                          if (inline and stmt.lineno <= ln == stmt.end_lineno)
                          or (not inline and ln == stmt.end_lineno + 1)), None)
            mod = ast.Module([stmt], type_ignores=[])
            if check is not None and isinstance(stmt, ast.Expr) and not (
                    isinstance(stmt.value, ast.Call) and getattr(stmt.value.func, "id", "") == "print"):
                value = eval(compile(ast.Expression(stmt.value), path, "eval"), namespace)
                results.append({"line": check, "actual": repr(value)})
                continue
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                exec(compile(mod, path, "exec"), namespace)
            out.write(buf.getvalue())
            if check is not None:
                results.append({"line": check, "actual": buf.getvalue()})
        return {"ok": True, "stdout": out.getvalue(), "checks": results}
    except BaseException:
        return {"ok": False, "stdout": out.getvalue(), "checks": results, "error": traceback.format_exc()}

for line in sys.stdin:
    res = run(json.loads(line))
    real_stdout.write(TAG + json.dumps(res) + "\n")
    real_stdout.flush()
'''
TAG = "\x00docs-test-result "


class PythonProcess:
    """One interpreter for the python blocks of a page (names carry over from block to block)."""

    def __init__(self, cwd: Path, env: dict) -> None:
        self.proc = subprocess.Popen([sys.executable, "-u", "-c", DRIVER], cwd=cwd, env=env, text=True,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)

    def run(self, block: Block, code: str, checks: dict) -> dict:
        request = {"path": str(block.page), "first": block.line + 1, "code": code,
                   "checks": {ln: inline for ln, (_, inline) in checks.items()}}
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        timer = threading.Timer(BLOCK_TIMEOUT, self.proc.kill)
        timer.start()
        noise = []
        try:
            for line in self.proc.stdout:
                if line.startswith(TAG):
                    res = json.loads(line[len(TAG):])
                    res["stdout"] = "".join(noise) + res["stdout"]
                    return res
                noise.append(line)  # written below Python (e.g. by a C library), or a warning
        finally:
            timer.cancel()
        return {"ok": False, "stdout": "".join(noise), "checks": [],
                "error": f"the python process ended (exit status {self.proc.wait()}; killed after "
                         f"{BLOCK_TIMEOUT:.0f} s?)"}

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()


def checks_of(block: Block) -> dict[int, tuple[list[str], bool]]:
    """{page line: (expected numbers, inline)} of the lines of a python block that show their values;
    inline: the comment ends a line of code (else it is a comment line after an expression)."""
    out = {}
    lines = block.code.splitlines()
    for k, text in enumerate(lines):
        code, hash_, comment = text.partition("#")
        if not hash_:
            continue
        numbers = values_comment(comment)
        if numbers is not None:
            out[block.line + 1 + k] = (numbers, bool(code.strip()))
    return out


# ------------------------------------------------------------------------------------------ a page
class PageRun:
    """The scratch directory of a page and what has run there so far (blocks run in page order)."""

    def __init__(self, page: Path, scratch: Path) -> None:
        self.page, self.scratch = page, scratch
        for rel in SCRATCH_COPIES:
            if (ROOT / rel).exists():
                shutil.copytree(ROOT / rel, scratch / rel)
        bin_dir = scratch / ".docs-test-bin"
        bin_dir.mkdir()
        for name, command in (("vibrobed", f'"{sys.executable}" -m vibrobed'), ("python", f'"{sys.executable}"'),
                              ("python3", f'"{sys.executable}"')):
            shim = bin_dir / name
            shim.write_text(f'#!/bin/sh\nexec {command} "$@"\n')
            shim.chmod(0o755)
        self.env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}", "MPLBACKEND": "Agg",
                    "COLUMNS": "200"}
        self.python: PythonProcess | None = None
        self.outcomes: dict[int, str | None] = {}  # block line -> None (ok) or the failure

    def bash(self, command: str) -> subprocess.CompletedProcess:
        return subprocess.run(["bash", "-e", "-o", "pipefail", "-c", command], cwd=self.scratch, env=self.env,
                              capture_output=True, text=True, timeout=BLOCK_TIMEOUT)

    def run(self, block: Block) -> str | None:
        """Run one block; None if it did what the page says, else the reason."""
        code = block.runnable_code()
        setup = block.marker("setup")
        if setup:
            for old, new in block.substitutions():
                setup = setup.replace(old, new)
            res = self.bash(setup)
            if res.returncode:
                return f"setup `{setup}` failed ({res.returncode}):\n{res.stdout}{res.stderr}"
        if block.lang == "python":
            if self.python is None:
                self.python = PythonProcess(self.scratch, self.env)
            res = self.python.run(block, code, checks_of(block))
            if not res["ok"]:
                return f"raised:\n{res['error']}\noutput:\n{res['stdout']}"
            wrong = []
            expected = checks_of(block)
            for check in res["checks"]:
                why = compare_values(expected[check["line"]][0], check["actual"])
                if why:
                    wrong.append(f"{block.page.name}:{check['line']}: {why}")
            missing = set(expected) - {c["line"] for c in res["checks"]}
            wrong += [f"{block.page.name}:{ln}: a comment of values after no statement" for ln in sorted(missing)]
            return "\n".join(wrong) or None
        if block.lang == "console":
            return self.console(code)
        res = self.bash(code)
        if res.returncode:
            return f"exit status {res.returncode}:\n--- stdout\n{res.stdout}--- stderr\n{res.stderr}"
        return None

    def console(self, code: str) -> str | None:
        steps: list[tuple[str, list[str]]] = []
        for line in code.splitlines():
            if line.startswith("$ "):
                steps.append((line[2:], []))
            elif steps:
                steps[-1][1].append(line.rstrip())
            elif line.strip():
                return f"console block: output {line!r} before any `$ ` command"
        for command, expected in steps:
            res = self.bash(command)
            if res.returncode:
                return f"`{command}`: exit status {res.returncode}:\n--- stdout\n{res.stdout}--- stderr\n{res.stderr}"
            got = [ln.rstrip() for ln in res.stdout.rstrip("\n").splitlines()]
            if expected and got != expected:
                diff = "\n".join(difflib.unified_diff(expected, got, "page", "output", lineterm=""))
                return f"`{command}` prints other lines than the page shows:\n{diff}"
        return None

    def close(self) -> None:
        if self.python is not None:
            self.python.close()


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    runs: dict[Path, PageRun] = {}

    def get(page: Path) -> PageRun:
        if page not in runs:
            runs[page] = PageRun(page, tmp_path_factory.mktemp(page.stem))
        return runs[page]

    yield get
    for r in runs.values():
        r.close()


@pytest.mark.parametrize("block", BLOCKS, ids=[b.id for b in BLOCKS])
def test_block(block: Block, pages):
    reason = block.marker("skip")
    if reason == "":
        pytest.fail(f"{block.id}: `docs-test: skip` without a reason: write <!-- docs-test: skip (why) -->",
                    pytrace=False)
    if reason is not None:
        pytest.skip(f"{block.id}: {reason}")
    page = pages(block.page)
    # the blocks above it first (in order), also when this one is selected alone (-k)
    for earlier in [b for b in ALL[block.page][0] if b.line < block.line]:
        if earlier.line not in page.outcomes and earlier.marker("skip") is None:
            page.outcomes[earlier.line] = page.run(earlier)
    failed_above = [ln for ln, why in page.outcomes.items() if why and ln < block.line]
    outcome = page.outcomes.get(block.line) if block.line in page.outcomes else page.run(block)
    page.outcomes[block.line] = outcome
    if outcome:
        above = f" (blocks above that failed: lines {failed_above})" if failed_above else ""
        pytest.fail(f"{block.id}{above}: {outcome}", pytrace=False)


def test_markers_are_well_formed_and_skips_have_reasons():
    problems = [p for page in PAGES for p in ALL[page][1]]
    assert not problems, "\n".join(problems)
    skipped = [(b.id, b.marker("skip")) for b in BLOCKS if b.marker("skip") is not None]
    print(f"{len(BLOCKS)} runnable blocks, {len(skipped)} skipped:")
    for where, why in skipped:
        print(f"  {where}: {why}")
    assert all(why for _, why in skipped)


def test_the_parser_sees_what_the_markers_say(tmp_path):
    """The rules above on a small page: tags, markers, reasons, values comments."""
    page = tmp_path / "page.md"
    page.write_text("text\n\n```python\nx = 1\nprint(x)  # 1\n```\n\n<!-- docs-test: skip (needs a cluster) -->\n"
                    "```bash\ndask scheduler\n```\n\n<!-- docs-test: skip -->\n```sh\nls\n```\n\n```toml\na = 1\n```\n"
                    "<!-- docs-test: quick (big.toml -> small.toml) -->\n<!-- docs-test: setup (touch f) -->\n"
                    "```console\n$ vibrobed run big.toml\nout\n```\n<!-- docs-test: later -->\n")
    blocks, problems = parse_page(page)
    assert [(b.line, b.lang) for b in blocks] == [(3, "python"), (9, "bash"), (14, "bash"), (23, "console")]
    assert blocks[1].marker("skip") == "needs a cluster" and blocks[2].marker("skip") == ""  # its test fails
    assert blocks[3].runnable_code() == "$ vibrobed run small.toml\nout\n" and blocks[3].marker("setup") == "touch f"
    assert problems == ["page.md:13: `docs-test: skip` needs a reason: "
                        "<!-- docs-test: skip (why this block is not run) -->",
                        "page.md:27: unknown docs-test marker 'later' (allowed: skip (reason), quick (OLD -> NEW), "
                        "setup (COMMAND))"]
    assert checks_of(blocks[0]) == {5: (["1"], True)}
    assert values_comment(" 5.5815 0.25082") == ["5.5815", "0.25082"]
    assert values_comment(" (5.58, 0.17, ())") == ["5.58", "0.17"]
    assert values_comment(" h0 = 0.97428: rows") is None and values_comment(" numpy copies") is None
    assert compare_values(["5.5815", "2.2316"], "5.581500839 2.23158\n") is None
    assert "shows 2.2316" in compare_values(["5.5815", "2.2316"], "5.58150 2.2317\n")
    assert "2 number(s)" in compare_values(["5.5815", "2.2316"], "5.5815\n")
    assert compare_values(["1.2e-3"], "0.00123") is None and compare_values(["1.2e-3"], "0.00126") is not None
    assert compare_values(["0.5"], "np.float64(0.49)") is None  # digits of a type name are not values
