"""The docs cannot drift: every `$ ...` transcript of README.md and docs/*.md is rerun and
its output compared with what is written (one test per transcript, named FILE:LINE).

How transcripts are written and run is in `transcripts.py`. When an output changes on
purpose, refresh the docs with `python tests/docs/transcripts.py --update` and review
`git diff`. The transcripts run two at a time in the background as soon as the first one is
needed, so the whole set costs about half its sequential time on two cores.

The unit tests at the end pin the transcript syntax itself (prompts, ellipses, `$?`).
"""
from __future__ import annotations

import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import transcripts  # noqa: E402

try:
    TRANSCRIPTS = transcripts.collect()
    PARSE_ERROR = None
except transcripts.TranscriptError as err:  # reported by test_docs_parse, not at collection
    TRANSCRIPTS, PARSE_ERROR = [], err
JOBS = 2


def test_docs_parse():
    assert PARSE_ERROR is None, str(PARSE_ERROR)
    assert len(TRANSCRIPTS) >= 10, "the docs lost their transcripts"
    readme = [t for t in TRANSCRIPTS if t.path.name == "README.md"]
    assert readme, "README.md has no transcript"


@pytest.fixture(scope="session")
def started(request):
    """`id → future` for every transcript selected in this session, started together."""
    wanted = [item.callspec.params["transcript"] for item in request.session.items
              if getattr(item, "function", None) is test_transcript]
    transcripts.warm_up()
    pool = ThreadPoolExecutor(max_workers=JOBS)
    futures = {t.id: pool.submit(transcripts.check, t) for t in wanted}
    yield futures
    pool.shutdown(wait=False, cancel_futures=True)


@pytest.mark.parametrize("transcript", [
    pytest.param(t, id=t.id, marks=[pytest.mark.slow] if t.slow else []) for t in TRANSCRIPTS])
def test_transcript(transcript, started):
    future = started.get(transcript.id)
    result = future.result() if future else transcripts.check(transcript)
    assert result.ok, (
        f"{transcript.id}: the output differs from the docs "
        "(refresh: python tests/docs/transcripts.py --update)\n" + result.diff())


# ------------------------------------------------------------------ the syntax itself


def _parse(text):
    return transcripts.parse(Path("example.md"), text)


def test_blocks_commands_and_outputs():
    text = ("Text.\n\n```console\n$ echo a\na\n$ echo b; echo c\nb\nc\n```\n\n"
            "```\nnot a transcript\n$ not run\n```\n\n  ```console slow\n  $ echo d\n  d\n  ```\n")
    with pytest.raises(transcripts.TranscriptError, match="must start with one"):
        _parse(text)
    text = text.replace("not a transcript\n$ not run\n", "not a transcript\n")
    first, second = _parse(text)
    assert [c.text for c in first.commands] == ["echo a", "echo b; echo c"]
    assert [c.expected for c in first.commands] == [["a"], ["b", "c"]]
    assert first.line == 4 and not first.slow
    assert second.slow and second.indent == "  " and second.commands[0].expected == ["d"]


def test_unknown_option_is_refused():
    with pytest.raises(transcripts.TranscriptError, match="unknown transcript option"):
        _parse("```console fast\n$ echo\n```\n")


def test_ellipsis():
    merge = transcripts.merge
    assert merge(["wrote x (... KiB)"], ["wrote x (12 KiB)"]) == ["wrote x (... KiB)"]
    assert merge(["a", "...", "z"], ["a", "b", "c", "z"]) == ["a", "...", "z"]
    assert merge(["a", "...", "z"], ["a", "z"]) == ["a", "...", "z"]
    # A stale line is replaced; the ellipses that still fit stay.
    assert merge(["x (... KiB)", "old"], ["x (3 KiB)", "new", "more"]) == \
        ["x (... KiB)", "new", "more"]
    assert merge(["a", "old", "...", "z"], ["a", "new", "b", "z"]) == ["a", "new", "...", "z"]
    assert merge([], ["new"]) == ["new"]
    assert merge(["gone"], []) == []
    # Whatever is merged matches what was printed: merging again changes nothing.
    for expected, actual in [(["a", "...", "y"], ["a", "b", "z"]), (["...", "q"], ["p"]),
                             (["x...y", "..."], ["xzy", "w", "x"]), (["a"], ["b", "a"])]:
        merged = merge(expected, actual)
        assert merge(merged, actual) == merged, (expected, actual, merged)


def test_status_and_state_carry_between_commands():
    t, = _parse("```console\n$ x=5; false\n$ echo \"$? $x\"\n1 5\n$ echo err >&2 | cat\nerr\n"
                "$ printf 'no newline'\nno newline\n```\n")
    result = transcripts.check(t)
    assert result.ok, result.diff()


def test_environment_is_plain():
    t, = _parse("```console\n$ env | grep -cE '^(COLUMNS|LINES|TERM|FORCE_COLOR)='\n0\n"
                "$ printenv NO_COLOR PYTHONIOENCODING\n1\nutf-8\n```\n")
    result = transcripts.check(t)
    assert result.ok, result.diff()


def test_update_rewrites_only_the_outputs(tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text("# Title\n\n- item\n\n  ```console\n  $ echo new\n  old\n  ```\n\nEnd.\n")
    results = [transcripts.check(t) for t in transcripts.parse(doc)]
    assert not results[0].ok and "+new" in results[0].diff()
    assert transcripts.rewrite(doc, results)
    assert doc.read_text() == "# Title\n\n- item\n\n  ```console\n  $ echo new\n  new\n  ```\n\nEnd.\n"
    assert all(transcripts.check(t).ok for t in transcripts.parse(doc))


def _matches(expected, actual):
    """An independent, exhaustive reading of the ellipsis rules (small inputs only)."""
    if not expected:
        return not actual
    head, rest = expected[0], expected[1:]
    if head == transcripts.ELLIPSIS:
        return any(_matches(rest, actual[k:]) for k in range(len(actual) + 1))
    return bool(actual) and transcripts._line_matches(head, actual[0]) \
        and _matches(rest, actual[1:])


def test_merge_agrees_with_the_rules_on_random_cases():
    import random

    rng = random.Random(8)
    words = ["a", "b", "ab", "...", "a...", "...b"]
    for _ in range(400):
        expected = [rng.choice(words) for _ in range(rng.randrange(5))]
        actual = [rng.choice(["a", "b", "ab", "ba"]) for _ in range(rng.randrange(5))]
        merged = transcripts.merge(expected, actual)
        assert (merged == expected) == _matches(expected, actual), (expected, actual)
        assert _matches(merged, actual), (expected, actual, merged)
