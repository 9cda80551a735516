"""Shell transcripts in the documentation: find them, rerun them, compare, refresh.

A *transcript* is a fenced code block (```` ``` ```` or ``~~~``) of README.md or docs/*.md
whose first line starts with ``$ ``. Each ``$ `` line is one command; the lines after it,
up to the next ``$ `` line or the end of the block, are what it prints (stdout and stderr
together, as on a terminal)::

    ```console
    $ kcm graph mechanisms/rrrp.yaml --format json | head -3
    {
      "mechanism": "RRRP linkage",
      "links": ["ground", "link1", "link2", "link3"],
    ```

The commands of one block run, in order, in one ``bash`` process with the repository root
as working directory, so ``$?``, variables and ``cd`` carry from one ``$`` line to the next
as in a terminal; pipes, redirections and ``; echo "exit status $?"`` work as written. The
environment is made deterministic: ``COLUMNS``, ``LINES``, ``TERM`` and the variables that
force colour are removed and ``NO_COLOR=1`` is set (rich then writes plain text, 80
columns wide, as into any pipe); output is UTF-8 and unbuffered (stderr lines appear where
the program wrote them); ``kcm`` and ``python`` are those of the interpreter running this
module. Standard input is empty.

Comparison is line by line, ignoring trailing whitespace and trailing blank lines. Output
that legitimately varies is written with an ellipsis, like doctest's ELLIPSIS (use it
sparingly, for file sizes and timings):

- ``...`` inside a line matches any text within that line: ``wrote /tmp/rrrp.html (... KiB)``;
- a line that is only ``...`` matches any number of lines, none included.

Words after the language in the opening fence are options: ```` ```console slow ```` marks a
transcript that takes more than a few seconds (pytest marker ``slow``; it still runs in
``python -m pytest -q``). Commands that write files should write under ``/tmp``.

Usage (from anywhere; the paths are relative to the repository root)::

    python tests/docs/transcripts.py --check     # rerun, print a diff of stale outputs; exit 1 if any
    python tests/docs/transcripts.py --update    # rerun and rewrite stale outputs in place
    python tests/docs/transcripts.py --list      # the transcripts, with their ids
    python tests/docs/transcripts.py --update docs/commands.md   # only some files

``--update`` keeps ellipsis lines where they still match and writes everything else as
the commands print it now; look at ``git diff`` afterwards.
"""
from __future__ import annotations

import argparse
import difflib
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence

ROOT = Path(__file__).resolve().parents[2]
PROMPT = "$ "
ELLIPSIS = "..."
TIMEOUT = 600.0  # seconds per transcript: a hang fails, it does not stall the suite
OPTIONS = {"slow"}  # the fence options this module knows
_FENCE = re.compile(r"^(?P<indent> *)(?P<fence>`{3,}|~{3,})(?P<info>.*)$")
_MARK = "\x1e kcm-transcript-end \x1e"  # printed after each command, to split the output
# Variables that would make the output depend on the terminal of whoever runs the tests.
_UNSET = ("COLUMNS", "LINES", "TERM", "FORCE_COLOR", "CLICOLOR_FORCE", "CLICOLOR",
          "TTY_COMPATIBLE", "TTY_INTERACTIVE", "PY_COLORS", "JUPYTER_COLUMNS",
          "JUPYTER_LINES")


class TranscriptError(ValueError):
    """A documentation file whose blocks cannot be read as transcripts."""


def doc_files(root: Path = ROOT) -> List[Path]:
    """README.md and docs/*.md: the files whose transcripts are checked."""
    files = [root / "README.md"] + sorted((root / "docs").glob("*.md"))
    return [f for f in files if f.is_file()]


@dataclass
class Command:
    line: int  # 1-based line of the `$ ` line in its file
    text: str  # the command, without the prompt
    expected: List[str]  # the output as written (may hold ellipses)


@dataclass
class Transcript:
    path: Path
    start: int  # 0-based index of the opening fence line
    end: int  # 0-based index of the closing fence line
    indent: str  # the fence's indentation (a block inside a list item)
    options: frozenset
    commands: List[Command] = field(default_factory=list)

    @property
    def line(self) -> int:
        return self.commands[0].line

    @property
    def id(self) -> str:
        try:
            name = self.path.resolve().relative_to(ROOT).as_posix()
        except ValueError:
            name = self.path.as_posix()
        return f"{name}:{self.line}"

    @property
    def slow(self) -> bool:
        return "slow" in self.options


def _clean(lines: Iterable[str]) -> List[str]:
    """Trailing whitespace and trailing blank lines removed."""
    out = [l.rstrip() for l in lines]
    while out and not out[-1]:
        out.pop()
    return out


def parse(path: Path, text: Optional[str] = None) -> List[Transcript]:
    """The transcripts of one Markdown file, in order."""
    lines = (path.read_text(encoding="utf-8") if text is None else text).split("\n")
    found: List[Transcript] = []
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, info = m["indent"], m["fence"], m["info"].strip()
        close = re.compile(rf"^ *{re.escape(fence[0])}{{{len(fence)},}}\s*$")
        j = i + 1
        while j < len(lines) and not close.match(lines[j]):
            j += 1
        if j == len(lines):
            raise TranscriptError(f"{path}:{i + 1}: code block never closed")
        body = [l[len(indent):] if l.startswith(indent) else l.lstrip(" ")
                for l in lines[i + 1:j]]
        first = next((k for k, l in enumerate(body) if l.strip()), None)
        prompts = [k for k, l in enumerate(body) if l.startswith(PROMPT)]
        if prompts and first != prompts[0]:
            raise TranscriptError(f"{path}:{i + 2 + first}: a block with `$ ` lines must "
                                  "start with one (else its commands would go unchecked)")
        if prompts:
            words = info.split()[1:]
            unknown = sorted(set(words) - OPTIONS)
            if unknown:
                raise TranscriptError(f"{path}:{i + 1}: unknown transcript option(s) "
                                      f"{', '.join(unknown)} (known: {', '.join(sorted(OPTIONS))})")
            t = Transcript(path, i, j, indent, frozenset(words))
            for n, k in enumerate(prompts):
                stop = prompts[n + 1] if n + 1 < len(prompts) else len(body)
                t.commands.append(Command(i + 2 + k, body[k][len(PROMPT):].strip(),
                                          _clean(body[k + 1:stop])))
            found.append(t)
        i = j + 1
    return found


def collect(files: Optional[Sequence[Path]] = None) -> List[Transcript]:
    """Every transcript of `files` (default: `doc_files()`)."""
    return [t for f in (files or doc_files()) for t in parse(Path(f))]


def environment() -> Dict[str, str]:
    """The environment the commands run in (see the module docstring)."""
    env = {k: v for k, v in os.environ.items() if k not in _UNSET}
    env.update(NO_COLOR="1", PYTHONIOENCODING="utf-8", PYTHONUNBUFFERED="1")
    bindir = str(Path(sys.executable).parent)
    env["PATH"] = bindir + os.pathsep + env.get("PATH", os.defpath)
    return env


def run(t: Transcript, timeout: float = TIMEOUT) -> List[List[str]]:
    """What each command of `t` prints now: one list of (cleaned) lines per command."""
    script = []
    for c in t.commands:
        script.append(c.text)
        # Print the mark without disturbing `$?` for the next command.
        script.append(f"__kcm_status=$?; printf '\\n%s\\n' '{_MARK}'; (exit $__kcm_status)")
    try:
        proc = subprocess.run(["bash", "-c", "\n".join(script) + "\n"], cwd=ROOT,
                              env=environment(), stdin=subprocess.DEVNULL,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              timeout=timeout)
        out, note = proc.stdout, None
    except subprocess.TimeoutExpired as e:
        out, note = e.stdout or b"", f"[transcripts.py: timed out after {timeout:g} s]"
    pieces = out.decode("utf-8", errors="replace").split("\n" + _MARK + "\n")
    pieces += [""] * (len(t.commands) + 1 - len(pieces))
    results = [_clean(p.split("\n")) for p in pieces[:len(t.commands)]]
    if note:
        k = min(len(pieces) - 1, len(t.commands)) - 1
        results[max(k, 0)].append(note)
    return results


def _line_matches(pattern: str, line: str) -> bool:
    if ELLIPSIS not in pattern:
        return pattern == line
    parts = [re.escape(p) for p in pattern.split(ELLIPSIS)]
    return re.fullmatch(".*".join(parts), line) is not None


def merge(expected: Sequence[str], actual: Sequence[str]) -> List[str]:
    """`actual`, keeping the lines of `expected` that match it (ellipses included).

    An alignment of least cost (an edit distance in which a `...` line absorbs any run of
    actual lines for free, and a stale line is preferably replaced in place): it equals
    `expected` exactly when `expected` matches `actual`, and otherwise it is the text to
    write back, with the ellipses that still fit. It always matches `actual`.
    """
    n, m = len(expected), len(actual)
    wild = [p == ELLIPSIS for p in expected]
    INF = n + m + 1
    cost = [[INF] * (m + 1) for _ in range(n + 1)]
    for j in range(m + 1):
        cost[n][j] = m - j
    for i in range(n - 1, -1, -1):
        for j in range(m, -1, -1):
            if wild[i]:
                best = cost[i + 1][j]
                if j < m:
                    best = min(best, cost[i][j + 1])
            else:
                best = 1 + cost[i + 1][j]  # the expected line goes
                if j < m:
                    best = min(best, 1 + cost[i][j + 1],  # an actual line is added
                               1 + cost[i + 1][j + 1])  # the expected line is replaced
                    if _line_matches(expected[i], actual[j]):
                        best = min(best, cost[i + 1][j + 1])
            cost[i][j] = best
    out: List[str] = []
    i = j = 0
    while i < n or j < m:
        if i == n:
            out.append(actual[j])
            j += 1
        elif wild[i]:
            if cost[i][j] == cost[i + 1][j]:
                out.append(ELLIPSIS)
                i += 1
            else:
                j += 1
        elif j < m and _line_matches(expected[i], actual[j]) \
                and cost[i][j] == cost[i + 1][j + 1]:
            out.append(expected[i])
            i, j = i + 1, j + 1
        elif j < m and cost[i][j] == 1 + cost[i + 1][j + 1]:  # replaced, in place
            out.append(actual[j])
            i, j = i + 1, j + 1
        elif j < m and cost[i][j] == 1 + cost[i][j + 1]:
            out.append(actual[j])
            j += 1
        else:
            i += 1
    return out


@dataclass
class Result:
    transcript: Transcript
    actual: List[List[str]]  # per command, as printed now
    merged: List[List[str]]  # per command, what --update writes
    seconds: float

    @property
    def ok(self) -> bool:
        return all(c.expected == new for c, new in zip(self.transcript.commands, self.merged))

    def diff(self) -> str:
        """A unified diff from the block as written to the block as it should read."""
        old, new = [], []
        for c, merged in zip(self.transcript.commands, self.merged):
            old += [PROMPT + c.text] + c.expected
            new += [PROMPT + c.text] + merged
        return "\n".join(difflib.unified_diff(old, new, f"{self.transcript.id} (as written)",
                                              f"{self.transcript.id} (as run now)",
                                              lineterm=""))


def check(t: Transcript, timeout: float = TIMEOUT) -> Result:
    """Run `t` and compare it with what is written."""
    start = time.monotonic()
    actual = run(t, timeout)
    merged = [merge(c.expected, a) for c, a in zip(t.commands, actual)]
    return Result(t, actual, merged, time.monotonic() - start)


def check_all(transcripts: Sequence[Transcript], jobs: int = 2) -> List[Result]:
    """`check` on each transcript, `jobs` at a time; the results in order."""
    warm_up()
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        return list(pool.map(check, transcripts))


def warm_up() -> None:
    """Build matplotlib's font cache, if missing, before any transcript runs (its one-time
    "building the font cache" message would otherwise land in the first drawing's output)."""
    subprocess.run([sys.executable, "-c", "import matplotlib.font_manager"], cwd=ROOT,
                   env=environment(), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, check=False)


def rewrite(path: Path, results: Sequence[Result]) -> bool:
    """Write the merged outputs of `results` (transcripts of `path`) into the file; True
    when the file changed."""
    old = path.read_text(encoding="utf-8")
    lines = old.split("\n")
    for r in sorted(results, key=lambda r: r.transcript.start, reverse=True):
        t = r.transcript
        body = []
        for c, merged in zip(t.commands, r.merged):
            body += [PROMPT + c.text] + merged
        lines[t.start + 1:t.end] = [(t.indent + l) if l else l for l in body]
    new = "\n".join(lines)
    if new != old:
        path.write_text(new, encoding="utf-8")
    return new != old


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog="See the module docstring for the transcript syntax.")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="rerun and print a diff of every stale transcript (default)")
    mode.add_argument("--update", action="store_true",
                      help="rerun and rewrite stale outputs in the files, in place")
    mode.add_argument("--list", action="store_true", help="list the transcripts")
    ap.add_argument("--skip-slow", action="store_true",
                    help="leave out transcripts marked slow")
    ap.add_argument("-j", "--jobs", type=int, default=2, help="transcripts run at once")
    ap.add_argument("--times", action="store_true",
                    help="print how long each transcript took, slowest first")
    ap.add_argument("files", nargs="*", type=Path,
                    help="Markdown files (default: README.md and docs/*.md)")
    args = ap.parse_args(argv)
    files = [f if f.is_absolute() else Path.cwd() / f for f in args.files] or doc_files()
    try:
        transcripts = collect(files)
    except TranscriptError as err:
        print(err, file=sys.stderr)
        return 2
    if args.skip_slow:
        transcripts = [t for t in transcripts if not t.slow]
    if args.list:
        for t in transcripts:
            print(f"{t.id}{'  [slow]' if t.slow else ''}  "
                  + " && ".join(c.text for c in t.commands))
        return 0
    start = time.monotonic()
    results = check_all(transcripts, args.jobs)
    stale = [r for r in results if not r.ok]
    if args.times:
        for r in sorted(results, key=lambda r: -r.seconds):
            print(f"{r.seconds:6.1f} s  {r.transcript.id}{'  [slow]' if r.transcript.slow else ''}")
        print()
    for r in stale:
        print(r.diff() if not args.update else f"updated {r.transcript.id}")
        print()
    if args.update:
        for f in files:
            rewrite(Path(f), [r for r in stale
                                  if r.transcript.path.resolve() == Path(f).resolve()])
    print(f"{len(results)} transcript(s), {len(stale)} stale"
          f"{' (rewritten)' if args.update and stale else ''}, "
          f"{time.monotonic() - start:.1f} s", file=sys.stderr)
    return 0 if args.update or not stale else 1


if __name__ == "__main__":
    import signal

    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `--list | head` ends quietly
    sys.exit(main())
