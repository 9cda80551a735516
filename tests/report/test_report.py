"""`kcm report`: one self-contained HTML page (no network: images inline, formulas as
images, no scripts) with every section of the analysis."""
from __future__ import annotations

import base64
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from kcm_cli import cli

from paths import ROOT
MECH = ROOT / "mechanisms"


def kcm(capsys, *args):
    with pytest.raises(SystemExit) as e:
        cli.main(list(args))
    out, err = capsys.readouterr()
    return e.value.code, out, err


class Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.srcs, self.hrefs, self.h2 = [], [], [], []
        self._in_h2 = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        if "src" in a:
            self.srcs.append(a["src"])
        if "href" in a:
            self.hrefs.append(a["href"])
        self._in_h2 = tag == "h2"

    def handle_endtag(self, tag):
        if tag == "h2":
            self._in_h2 = False

    def handle_data(self, data):
        if self._in_h2:
            self.h2.append(data.strip())


@pytest.fixture(scope="module")
def fourbar_page(tmp_path_factory):
    path = tmp_path_factory.mktemp("r") / "fourbar.html"
    with pytest.raises(SystemExit) as e:
        cli.main(["report", str(MECH / "fourbar.yaml"), "-o", str(path)])
    assert e.value.code == 0
    text = path.read_text(encoding="utf-8")
    p = Page()
    p.feed(text)
    return text, p


def test_self_contained(fourbar_page):
    text, p = fourbar_page
    assert "<script" not in text and "MathJax" not in text
    assert not p.hrefs
    assert p.srcs and all(s.startswith("data:image/png;base64,") for s in p.srcs)
    for s in p.srcs:
        assert base64.b64decode(s.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    assert not re.search(r"(src|href)\s*=\s*[\"']https?:", text)


def test_sections(fourbar_page):
    text, p = fourbar_page
    for h in ("Summary", "The mechanism", "Kinematic constraint map F", "Reduced Jacobian",
              "Singular set and Grashof-type conditions", "Design check", "Assembly modes",
              "C-space"):
        assert h in p.h2
    assert "loop-J0-J1-J2-J3" in text
    assert "regular" in text
    # Formulas as images: one per KCM row at least (8 rows), plus the factors.
    assert sum(1 for s in re.findall(r'alt="F_\{\d+\}', text)) == 8


def test_bad_output_name(capsys, tmp_path):
    code, out, err = kcm(capsys, "report", str(MECH / "fourbar.yaml"), "-o",
                         str(tmp_path / "r.pdf"))
    assert code == 2 and "html" in err


def test_singular_design_report(capsys, tmp_path):
    path = tmp_path / "rrrp.html"
    code, out, err = kcm(capsys, "report", str(MECH / "rrrp.yaml"), "-o", str(path), "--set",
                         "d0=0.5,l1=2,l2=1.5,d3=1")
    assert code == 0, err
    text = path.read_text(encoding="utf-8")
    assert "singular</span>: the design lies on" in text


# ------------------------------------------------- degenerate input and budgets


def test_base_only_report(capsys, tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text("name: base only\nlinks: [ground]\nbase: ground\njoints: []\n")
    page = tmp_path / "b.html"
    code, out, err = kcm(capsys, "report", str(path), "-o", str(page))
    assert code == 0, err
    assert "nothing to assemble or draw" in page.read_text(encoding="utf-8")


def test_report_past_the_deadline_is_incomplete_but_written():
    import time

    from kcm_cli.deadline import Deadline
    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.numeric.dossier import build_dossier
    from kcm_cli.report.html import page as html_page
    from kcm_cli.singular.analyse import analyse

    def report_page(mech, analysis, deadline=None):
        return html_page(build_dossier(mech, analysis, deadline=deadline), deadline)

    mech = load_mechanism(str(MECH / "fourbar.yaml"))
    analysis = analyse(mech)
    t = time.monotonic()
    page = report_page(mech, analysis, deadline=Deadline(at=t - 1))
    assert time.monotonic() - t < 10
    assert not page.complete
    assert {"the design check", "the assembly and its picture",
            "the C-space trace"} <= set(page.skipped)
    assert "Incomplete: the time budget ran out" in page.html
    assert "Not computed: the design check" in page.html
    assert "<code>F_{1} = " in page.html  # formulas as text
    assert report_page(mech, analysis).complete


def test_report_out_of_time_exits_3(capsys, tmp_path):
    page = tmp_path / "t.html"
    code, out, err = kcm(capsys, "report", str(MECH / "rrrp.yaml"), "-o", str(page),
                         "--timeout", "0.1")
    assert code == 3 and page.exists()
    assert err.startswith("kcm: ")
