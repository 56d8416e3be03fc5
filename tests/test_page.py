"""The results page of `make reproduce` (verification.page), built by verification.reproduce from a small
synthetic results folder: four jobs' summary files, tiny PNGs, an evidence file missing on purpose.

Against the data in those files: every <img src> and <a href> of index.html resolves (a file under the folder
or an id on the page; read with html.parser), the failing claims come first in every group, the counts on the
cards and in the header equal the counts of the verdicts in the data, and index.md carries the same claims.
"""
import re
import struct
import zlib
from collections import Counter
from html.parser import HTMLParser
from pathlib import Path

import pytest

from coatimpact.runs.summary import (FAILS, HOLDS, MEASURED, NOT_AVAILABLE, JobHeading, read_summary, section_of,
                                     write_summary)


def write_png(path: Path, width: int = 4, height: int = 3) -> None:
    """A valid grey PNG of width x height pixels."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\x00" + b"\x80" * width for _ in range(height))
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def claim(text, where, verdict, **kw):
    return dict(claim=text, where=where, paper="p", ours="o", verdict=verdict, **kw)


#: job -> (summary file name, pictures (file, caption, figure), claims, evidence files to create)
JOBS = {
    "analytic": ("summary.json", [("fig3.png", "Fig. 3: d_m against lambda", None)],
                 [claim("Eq. 23 within 1 %", "Sec. 2.3, Fig. 3", HOLDS, evidence="claims.md"),
                  claim("Eq. 6 within 2.6 %", "Sec. 2.2", HOLDS, evidence="claims.md"),
                  claim("Table 1 shallow fits", "Table 1", FAILS, evidence="claims.md"),
                  claim("Eq. 35 against the ODE", "App. A4 / Sec. 3.2-3.3", MEASURED, evidence="claims.md")],
                 ["claims.md"]),
    "calibration": ("summary_quick.json", [("fig2.png", "Fig. 2: static F-delta", None)],
                    [claim("gamma1 tends to 1", "App. A2, Fig. A3(a)", FAILS, evidence="report_quick.md"),
                     claim("Eq. 64 fits", "App. A2, Fig. A3(b)", MEASURED, evidence="report_quick.md")],
                    ["report_quick.md"]),
    "fig4": ("summary.json", [("fig4.png", "Fig. 4: contact depth", None),
                              ("fig7_8_10_fem.png", "Figs. 7, 10(b) with the FEM points", ["Fig. 7", "Fig. 10", "Fig. 8"])],
             [claim("HAM 0th order", "Sec. 3.1, Fig. 4", HOLDS), claim("HAM 1st order", "Sec. 3.1, Fig. 4", FAILS),
              claim("the FEM's d_m", "Sec. 3.1, Fig. 4", MEASURED), claim("HAM 2nd order", "Sec. 3.1, Fig. 4", HOLDS)],
             []),                                                    # report.md missing: the page says so
    "fig6": ("summary.json", [("other.png", "Conclusion (2): xi against V0", None)],
             [claim("unified within 3 %", "beyond the paper; Figs. 7, 10", NOT_AVAILABLE),
              claim("literature experiments", "Sec. 3.5, Fig. 13", "not checkable here"),
              claim("bare plate unchanged", "Sec. 3.1, Fig. 6(b)", HOLDS)],
             ["report.md"]),
}


@pytest.fixture
def page(tmp_path):
    """(results folder, index.md text, index.html text, {job: its summary as read back})."""
    from coatimpact.verification.reproduce import jobs_for, write_index
    jobs = [j for j in jobs_for("quick", tmp_path, 1) if j.name in JOBS]
    for j in jobs:
        name, pictures, claims, evidence = JOBS[j.name]
        j.out.mkdir(parents=True)
        for file, _, _ in pictures:
            write_png(j.out / file)
        for file in evidence:
            (j.out / file).write_text("# evidence\n")
        write_summary(j.out, JobHeading(j.name, f"title of {j.name}", "make x", "quick"),
                      [dict(file=f, caption=c, figure=g) for f, c, g in pictures], claims, f"settings of {j.name}",
                      name=name)
        j.code, j.wall, j.status = 0, 3.0, "ok"
    md, htm = write_index(jobs, "quick", tmp_path, 12.0, "budget line")
    data = {j.name: read_summary(j.summary) for j in jobs}
    return tmp_path, md.read_text(), htm.read_text(), data


def all_claims(data):
    return [c for s in data.values() for c in s["claims"]]


def group_of(c) -> str:
    return c["figure"][0] if c["figure"] else section_of(c["where"])


def word(verdict: str) -> str:
    """How the counts name a verdict."""
    return "measured" if verdict == MEASURED else verdict


class Structure(HTMLParser):
    """From the page: ids, image sources, link targets; the verdict class of each claim row per claims group;
    the badges of each card and of the header's total."""

    def __init__(self):
        super().__init__()
        self.ids, self.images, self.links = set(), [], []
        self.rows, self.cards, self.total = {}, {}, Counter()
        self._group = self._card = None
        self._in = []                               # the open spans whose text we read: 'name' or 'badge'
        self._in_total = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        cls = a.get("class") or ""
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "img":
            self.images.append(a["src"])
        if tag == "a" and "href" in a:
            self.links.append(a["href"])
        if tag == "h3" and a.get("id", "").startswith("claims-"):
            self._group = a["id"]
            self.rows[self._group] = []
        if tag == "tr" and cls.startswith("k-") and self._group:
            self.rows[self._group].append(cls)
        if tag == "a" and "card" in cls.split():
            self._card = {"name": "", "badges": Counter()}
        if tag == "p" and cls == "total":
            self._in_total = True
        if tag == "span":
            self._in.append("name" if cls == "name" else "badge" if cls.startswith("badge") else "")

    def handle_endtag(self, tag):
        if tag == "span" and self._in:
            self._in.pop()
        if tag == "a" and self._card is not None:
            self.cards[self._card["name"]] = self._card["badges"]
            self._card = None
        if tag == "p":
            self._in_total = False

    def handle_data(self, text):
        if not self._in or not self._in[-1]:
            return
        if self._in[-1] == "name" and self._card is not None:
            self._card["name"] += text
        elif self._in[-1] == "badge":
            n, w = text.split(" ", 1)
            target = self._card["badges"] if self._card is not None else self.total if self._in_total else None
            if target is not None:
                target[w] += int(n)


def structure(text: str) -> Structure:
    s = Structure()
    s.feed(text)
    return s


def test_every_image_and_link_of_the_page_resolves(page):
    root, _, htm, _ = page
    s = structure(htm)
    assert len(s.images) >= 5 and len(s.links) > 20
    for src in s.images:
        assert not src.startswith(("http:", "https:", "/", "#")) and (root / src).is_file(), src
    for href in s.links:
        if href.startswith("#"):
            assert href[1:] in s.ids, href
        else:
            assert not re.match(r"[a-z]+:", href) and (root / href).exists(), href
    from coatimpact.verification.page import unresolved
    assert unresolved(htm, root) == []
    # the figure a claim names without a picture (Fig. A3, Fig. 13) still has its anchor; a missing evidence file
    # is said, not linked
    assert {"fig-a3", "fig-13", "fig-8", "claims-fig-4", "claims-sec-2-2"} <= s.ids
    assert htm.count(">missing</td>") == len(JOBS["fig4"][2])


def test_the_link_check_finds_what_points_nowhere(tmp_path):
    from coatimpact.verification.page import unresolved
    write_png(tmp_path / "a.png")
    text = ('<p id="here"></p><img src="a.png"><img src="b.png"><a href="#here">1</a><a href="#gone">2</a>'
            '<a href="a.png#here">3</a><a href="c/report.md">4</a><a href="https://example.org">5</a>')
    assert unresolved(text, tmp_path) == ["img b.png: no such file", "a #gone: no such id",
                                          "a c/report.md: no such file", "a https://example.org: external"]


def test_failing_claims_come_first_in_every_group(page):
    _, _, htm, data = page
    s = structure(htm)
    rank = {"k-fails": 0, "k-other": 1, "k-na": 2, "k-measured": 3, "k-holds": 4}
    assert len(s.rows) == len({group_of(c) for c in all_claims(data)})
    for group, classes in s.rows.items():
        ranks = [rank[c] for c in classes]
        assert ranks == sorted(ranks), (group, classes)
    # Fig. 4's FAILS was the job's second claim; on the page it is the first row
    assert s.rows["claims-fig-4"] == ["k-fails", "k-measured", "k-holds", "k-holds"]


def test_the_counts_on_the_page_are_the_counts_of_the_verdicts(page):
    _, md, htm, data = page
    claims = all_claims(data)
    s = structure(htm)
    assert s.total == Counter(word(c["verdict"]) for c in claims)
    expected = {}
    for c in claims:
        expected.setdefault(group_of(c), Counter())[word(c["verdict"])] += 1
    for name, badges in s.cards.items():
        assert badges == expected.get(name, Counter()), name
    assert set(expected) <= set(s.cards)
    assert {"Fig. 2", "Fig. 7", "Fig. 8", "Fig. 10", "title of fig6"} <= set(s.cards)        # pictures, no claim
    assert f"**{len(claims)} claims**" in md and f"{len(claims)} claims</b>" in htm


def test_index_md_carries_the_same_claims(page):
    root, md, _, data = page
    section = md[md.index("## Claims"):md.index("## Figures")]
    rows = [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("| verdict |")]
    got = Counter(tuple(cell.strip() for cell in row.strip("|").split(" | ")[:2]) for row in rows)
    assert got == Counter((c["verdict"], c["claim"]) for c in all_claims(data))
    for link in re.findall(r"\]\(([^)\s]+)\)", md):            # markdown links are files (no page anchors)
        assert (root / link).exists(), link
    assert "Wall-time budget: budget line" in md and "## Run times" in md
