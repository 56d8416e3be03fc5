"""The results page of `make reproduce`: results/index.html and results/index.md, from the jobs' summary files
(coatimpact.runs.summary), both with the same claims.

From the top: the count of each verdict and the failing claims; at a glance, one card per paper figure (its
first picture as a thumbnail) and per section that has claims, with its counts of each verdict; the claims,
grouped by paper figure (a claim's first figure) or, without one, by section, the failing ones first, each
linked to its figure on the page and to its evidence file; the figures, grouped the same way, each with its
caption and its job's settings line; the tables; the run times. Plain HTML with an inline style sheet: no
script, no external resource. `unresolved` lists the links and images of a page that point nowhere,
`screenshot` renders its top with headless Chromium, `browser_check` loads it there and reports what did not
load.
"""
from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

from coatimpact.runs.summary import FAILS, HOLDS, MEASURED, NOT_AVAILABLE, section_of
from coatimpact.runs.text import cell, md_table as common_md_table

#: The verdicts the jobs compute (coatimpact.runs.summary's vocabulary, which verification.claims.verdict and
#: verification.studies.common.verdict return), as (kind, verdict, the word the counts use), the failing kinds
#: first: the order of the rows in a group.
KINDS = (("fails", FAILS, FAILS), ("na", NOT_AVAILABLE, NOT_AVAILABLE), ("measured", MEASURED, "measured"),
         ("holds", HOLDS, HOLDS))
KIND_OF = {v: k for k, v, _ in KINDS}
WORD = {k: w for k, _, w in KINDS}
ORDER = {k: i for i, (k, _, _) in enumerate(KINDS)}
#: The style of a verdict outside KINDS (counted under its own words, after the failing ones).
OTHER = "other"


def kind_of(verdict: str) -> str:
    """'fails', 'na', 'measured', 'holds' for the verdicts of KINDS, OTHER for any other."""
    return KIND_OF.get(verdict, OTHER)


def count_key(verdict: str) -> str:
    """What a verdict is counted as: its kind (KINDS), or the verdict itself when it is none of them."""
    return KIND_OF.get(verdict, verdict)


def style(key: str) -> str:
    """The CSS class of a count key or kind."""
    return key if key in ORDER else OTHER


def counts(claims) -> dict[str, int]:
    """{count key: number of claims}: the kinds of KINDS (zeros included), then every other verdict met."""
    out = {k: 0 for k, _, _ in KINDS}
    for c in claims:
        k = count_key(c["verdict"])
        out[k] = out.get(k, 0) + 1
    return out


def rank(verdict: str) -> int:
    """A verdict's place in a group: FAILS, then any verdict outside KINDS, then the rest of KINDS in order."""
    k = kind_of(verdict)
    return 0 if k == "fails" else 1 if k == OTHER else 1 + ORDER[k]


def failing_first(claims) -> list[dict]:
    """The claims in the order of `rank` (failing first), the jobs' order kept within a rank."""
    return sorted(claims, key=lambda c: rank(c["verdict"]))


def slug(text: str) -> str:
    """An anchor name: 'Fig. A6' -> 'fig-a6', 'Sec. 2.2' -> 'sec-2-2'."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "x"


def natural(text: str) -> list:
    """A sort key that orders the numbers in `text` by value ('Fig. 4' before 'Fig. 12')."""
    return [(0, int(s), "") if s.isdigit() else (1, 0, s) for s in re.split(r"(\d+)", text) if s]


#: Section groups in this order after the paper figures (a label starting with none of them comes last).
SECTION_ORDER = ("Sec.", "Table", "App.", "Conclusion")


def group_order(group: "Group") -> tuple:
    """Paper figures first (Fig. 2 ... Fig. 13, then Fig. A3 ...), then sections (SECTION_ORDER), then the rest,
    then the pictures that show no paper figure."""
    if group.kind == "figure":
        appendix = group.key.startswith("Fig. A")
        return (0, appendix, natural(group.key))
    if group.kind == "section":
        rank = next((i for i, p in enumerate(SECTION_ORDER) if group.key.startswith(p)), len(SECTION_ORDER))
        return (1, rank, natural(group.key))
    return (2, 0, natural(group.key))


@dataclass
class Group:
    """The claims and pictures of one paper figure (kind 'figure'), of one section without a figure ('section'),
    or the pictures of one job that show no paper figure ('pictures', key = the job's title)."""
    key: str
    kind: str
    claims: list = field(default_factory=list)
    pictures: list = field(default_factory=list)     # the pictures whose first paper figure this is
    also: list = field(default_factory=list)         # the pictures that show it beside another figure

    @property
    def anchor(self) -> str:
        """The id of the group's figures on the page (fig-4; pics-<title> for a job's other pictures)."""
        return slug(self.key) if self.kind == "figure" else f"pics-{slug(self.key)}"

    @property
    def claims_anchor(self) -> str:
        return f"claims-{slug(self.key)}"

    @property
    def thumbnail(self) -> dict | None:
        return (self.pictures or self.also or [None])[0]


def claim_key(claim: dict) -> tuple[str, str]:
    """(key, kind) of the group a claim belongs to: its first paper figure, else its section."""
    return (claim["figure"][0], "figure") if claim.get("figure") else (section_of(claim["where"]), "section")


def picture_key(picture: dict) -> tuple[str, str]:
    """(key, kind) of the group a picture belongs to: its first paper figure, else its job's title."""
    return (picture["figure"][0], "figure") if picture.get("figure") else (picture["title"], "pictures")


def build_groups(claims: list[dict], pictures: list[dict]) -> list[Group]:
    """The groups of the page in order (group_order): every paper figure a claim or a picture names has one
    (so that every figure link has its anchor), every section with a figureless claim, every job with a picture
    of no paper figure. A group's claims are failing first."""
    groups: dict[tuple[str, str], Group] = {}

    def get(key, kind):
        return groups.setdefault((key, kind), Group(key, kind))

    for c in claims:
        get(*claim_key(c)).claims.append(c)
        for label in c.get("figure", [])[1:]:
            get(label, "figure")
    for p in pictures:
        get(*picture_key(p)).pictures.append(p)
        for label in p.get("figure", [])[1:]:
            get(label, "figure").also.append(p)
    for g in groups.values():
        g.claims = failing_first(g.claims)
    return sorted(groups.values(), key=group_order)


def number_claims(groups: list[Group]) -> None:
    """Give every claim its row id on the page (claim-1, claim-2, ... in page order)."""
    n = 0
    for g in groups:
        for c in g.claims:
            n += 1
            c["row_id"] = f"claim-{n}"


def picture_id(picture: dict) -> str:
    return f"pic-{slug(picture['job'])}-{slug(Path(picture['file']).stem)}"


@dataclass
class Page:
    """What the page shows. claims: claim rows with `job` and `href` (the evidence file relative to the page, or
    None when it is missing); pictures: figure entries with `job`, `title`, `settings` and `src` (relative to
    the page); runs: (header, rows) of the run-time table; tables: rows (name, cell); a cell is text or
    ("link", text, href)."""
    title: str
    meta: str
    claims: list
    pictures: list
    runs: tuple
    tables: list
    timing: str | None = None
    note: str = "Verdicts are computed from the numbers in the evidence file."
    groups: list = field(init=False)

    def __post_init__(self):
        self.groups = build_groups(self.claims, self.pictures)
        number_claims(self.groups)


def count_text(n: dict[str, int], skip_zero: bool = True) -> str:
    """'12 holds, 1 FAILS, 3 measured' (kinds with no claim left out when skip_zero)."""
    return ", ".join(f"{v} {WORD.get(k, k)}" for k, v in n.items() if v or not skip_zero) or "no claim"


def group_by_key(page: Page) -> dict[tuple[str, str], Group]:
    return {(g.key, g.kind): g for g in page.groups}


# --- markdown ----------------------------------------------------------------------------------------------------

def md_link(c) -> str:
    """A ("link", text, href) cell as a markdown link; any other cell as it is."""
    return f"[{c[1]}]({c[2]})" if isinstance(c, tuple) and c[0] == "link" else c


def md_lines(header, rows) -> list[str]:
    """The lines of a markdown table (coatimpact.runs.text.md_table: '|' in a cell escaped) and a blank line."""
    return common_md_table([[md_link(c) for c in r] for r in rows], header).splitlines() + [""]


def md_figure_cell(claim: dict, groups: dict) -> str:
    """The figures of a claim, each linked to its first picture's file (markdown has no page anchors)."""
    out = []
    for label in claim.get("figure", []):
        thumb = groups[(label, "figure")].thumbnail
        out.append(md_link(("link", label, thumb["src"])) if thumb else label)
    return ", ".join(out) or "-"


def render_md(page: Page) -> str:
    """index.md: the same groups and claims as the HTML page, in markdown."""
    by_key = group_by_key(page)
    total = counts(page.claims)
    lines = [f"# {page.title}", "", page.meta, "",
             f"**{len(page.claims)} claims**: {count_text(total)}. {page.note}", "", "## At a glance", ""]
    shown = [k for k, v in total.items() if v]
    lines += md_lines(["figure or section", "claims", *(f"{WORD.get(k, k)} (n)" for k in shown), "picture"],
                      [(g.key, str(len(g.claims)), *(str(counts(g.claims).get(k, 0)) for k in shown),
                        ("link", Path(g.thumbnail["file"]).name, g.thumbnail["src"]) if g.thumbnail else "-")
                       for g in page.groups])
    lines += ["## Claims", ""]
    for g in page.groups:
        if g.claims:
            lines += [f"### {g.key} ({count_text(counts(g.claims))})", ""]
            lines += md_lines(["verdict", "claim", "where", "paper", "ours", "figure", "evidence"],
                              [(c["verdict"], c["claim"], c["where"], c["paper"], c["ours"], md_figure_cell(c, by_key),
                                ("link", c["href"], c["href"]) if c["href"] else "missing") for c in g.claims])
    lines += ["## Figures", ""]
    for g in page.groups:
        if not (g.pictures or g.also):
            continue
        lines += [f"### {g.key}", ""]
        for p in g.pictures:
            lines += [f"![{cell(p['caption'][:80])}]({p['src']})", "", f"*{p['caption']}* ({p['job']})", ""]
            if p.get("settings"):
                lines += [f"Settings: {p['settings']}", ""]
        if g.also:
            lines += ["Also in: " + ", ".join(md_link(("link", Path(p["file"]).name, p["src"])) for p in g.also), ""]
    lines += ["## Tables", ""] + md_lines(["table", "file"], page.tables)
    lines += ["## Run times", ""] + ([f"Wall-time budget: {page.timing}", ""] if page.timing else [])
    lines += md_lines(*page.runs)
    return "\n".join(lines)


# --- HTML ----------------------------------------------------------------------------------------------------------

STYLE = """
body{font:14px/1.45 system-ui,-apple-system,"Segoe UI",sans-serif;color:#222;max-width:1500px;margin:0 auto;
  padding:0 1.2em 3em}
h1{font-size:1.5em;margin:.8em 0 .2em}h2{border-bottom:2px solid #ddd;padding-bottom:.15em;margin-top:1.6em}
h3{margin:1.1em 0 .4em}h4{margin:.9em 0 .3em;color:#444}a{color:#0b57a3}
.meta{color:#555;margin:.2em 0 .6em}nav a{margin-right:1.1em}.note{color:#666;font-size:.9em}
.badge{display:inline-block;padding:0 .5em;border-radius:.7em;font-size:.85em;margin:0 .25em .15em 0;
  white-space:nowrap;font-weight:normal}
.badge.k-fails{background:#fbd5d5;color:#8a0000}.badge.k-na{background:#e8e8e8;color:#444}
.badge.k-measured{background:#dde9f7;color:#123e6b}.badge.k-holds{background:#d6f0d6;color:#14501a}
.badge.k-other{background:#fdf0c8;color:#5c4400}
.total .badge{font-size:1em;padding:.1em .7em}
.cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(165px,1fr));gap:10px}
.card{display:block;border:1px solid #ccc;border-radius:6px;padding:6px 7px;text-decoration:none;color:inherit;
  background:#fff}.card:hover{border-color:#0b57a3}.card.hasfails{border:2px solid #c62828}
.card img{display:block;width:100%;height:100px;object-fit:contain;background:#fafafa;margin-bottom:4px}
.card .name{font-weight:600;display:block;margin-bottom:2px}.card .badge{font-size:.78em}
.sections{grid-template-columns:repeat(auto-fill,minmax(150px,1fr))}.sections .card{padding:4px 7px}
ul.failing{columns:2 520px;column-gap:2em;margin:.3em 0;padding-left:1.2em}
ul.failing li{margin:.1em 0;break-inside:avoid}
table{border-collapse:collapse;font-size:.86em;width:100%}td,th{border:1px solid #ddd;padding:3px 6px;
  vertical-align:top;text-align:left;overflow-wrap:anywhere}th{background:#f3f3f3}
table.claims{table-layout:fixed}tr.k-fails td{background:#fff3f3}
td.v{font-weight:600}tr.k-fails td.v{background:#fbd5d5;color:#8a0000}tr.k-na td.v{background:#e8e8e8}
tr.k-measured td.v{background:#dde9f7;color:#123e6b}tr.k-holds td.v{background:#d6f0d6;color:#14501a}
tr.k-other td.v{background:#fdf0c8}td.ev{font-size:.92em}
.figgroups{display:grid;grid-template-columns:repeat(auto-fill,minmax(620px,1fr));gap:6px 22px}
.figgroup.wide{grid-column:1/-1}.pics{display:grid;grid-template-columns:repeat(auto-fill,minmax(620px,1fr));
  gap:14px}figure{margin:0}figure img{max-width:100%;border:1px solid #eee}figcaption{font-size:.84em}
.settings{color:#555;font-size:.92em}.up{font-size:.8em;font-weight:normal;margin-left:.6em}
"""
#: Column widths of the claim tables (the same in every group): verdict, claim, where, paper, ours, figure, evidence.
CLAIM_COLUMNS = (("verdict", 8), ("claim", 29), ("where", 9), ("paper", 10), ("ours", 28), ("figure", 6),
                 ("evidence", 10))


def esc(text) -> str:
    return html.escape(str(text))


def html_cell(c) -> str:
    if isinstance(c, tuple) and c[0] == "link":
        return f'<a href="{esc(c[2])}">{esc(c[1])}</a>'
    return esc(c)


def html_table(header, rows) -> str:
    head = "".join(f"<th>{esc(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html_cell(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def badges(n: dict[str, int], skip_zero: bool = True) -> str:
    """The counts as coloured badges ('3 holds' ...); 'no claim' when there is none."""
    out = [f'<span class="badge k-{style(k)}">{v} {esc(WORD.get(k, k))}</span>' for k, v in n.items()
           if v or not skip_zero]
    return "".join(out) or '<span class="note">no claim</span>'


def html_header(page: Page) -> list[str]:
    """Title, run line, contents and the total counts."""
    return [f"<h1>{esc(page.title)}</h1>", f'<p class="meta">{esc(page.meta)}</p>',
            '<nav><a href="#glance">At a glance</a><a href="#failing">Failing claims</a><a href="#claims">Claims</a>'
            '<a href="#figures">Figures</a><a href="#tables">Tables</a><a href="#runs">Run times</a></nav>',
            f'<p class="total"><b>{len(page.claims)} claims</b> {badges(counts(page.claims))} '
            f'<span class="note">{esc(page.note)}</span></p>']


def html_card(g: Group) -> str:
    """A group's card: its thumbnail (none for a section), name and counts; it links to its claims (or to its
    figures when it has no claim)."""
    n = counts(g.claims)
    target = g.claims_anchor if g.claims else g.anchor
    thumb = g.thumbnail
    img = f'<img src="{esc(thumb["src"])}" alt="{esc(g.key)}">' if thumb and g.kind != "section" else ""
    cls = "card hasfails" if n["fails"] else "card"
    return f'<a class="{cls}" href="#{target}">{img}<span class="name">{esc(g.key)}</span>{badges(n)}</a>'


def html_glance(page: Page) -> list[str]:
    """The cards: paper figures and the pictures of no paper figure (with thumbnails), then the sections."""
    pictured = [g for g in page.groups if g.kind != "section"]
    sections = [g for g in page.groups if g.kind == "section"]
    out = ['<h2 id="glance">At a glance</h2>', '<div class="cards">' + "".join(map(html_card, pictured)) + "</div>"]
    if sections:
        out += ["<h4>Claims without a paper figure, by section</h4>",
                '<div class="cards sections">' + "".join(map(html_card, sections)) + "</div>"]
    return out


def html_failing(page: Page) -> list[str]:
    """The failing claims in page order, each linked to its row."""
    bad = [c for g in page.groups for c in g.claims if kind_of(c["verdict"]) == "fails"]
    items = "".join(f'<li><a href="#{c["row_id"]}">{esc(c["claim"])}</a> <span class="note">({esc(c["where"])}; '
                    f'{esc(c["job"])})</span></li>' for c in bad)
    return [f'<h2 id="failing">Failing claims ({len(bad)})</h2>',
            f'<ul class="failing">{items}</ul>' if bad else '<p class="note">None.</p>']


def html_figure_links(claim: dict, by_key: dict) -> str:
    """The claim's paper figures, each linked to its group of pictures on the page."""
    return ", ".join(f'<a href="#{by_key[(label, "figure")].anchor}">{esc(label)}</a>'
                     for label in claim.get("figure", [])) or "-"


def path_text(path: str) -> str:
    """A path as link text that may break after each '/'."""
    return "/<wbr>".join(esc(part) for part in path.split("/"))


def html_claim_row(c: dict, by_key: dict) -> str:
    evidence = f'<a href="{esc(c["href"])}">{path_text(c["href"])}</a>' if c["href"] else "missing"
    return (f'<tr id="{c["row_id"]}" class="k-{style(count_key(c["verdict"]))}"><td class="v"><b>{esc(c["verdict"])}'
            f"</b></td><td>{esc(c['claim'])}</td><td>{esc(c['where'])}</td><td>{esc(c['paper'])}</td>"
            f"<td>{esc(c['ours'])}</td><td>{html_figure_links(c, by_key)}</td><td class=\"ev\">{evidence}</td></tr>")


def claims_table_head() -> str:
    cols = "".join(f'<col style="width:{w}%">' for _, w in CLAIM_COLUMNS)
    return f"<colgroup>{cols}</colgroup><thead><tr>" + "".join(f"<th>{h}</th>" for h, _ in CLAIM_COLUMNS) \
        + "</tr></thead>"


def html_claims(page: Page) -> list[str]:
    """One table per group with claims, failing rows first."""
    by_key = group_by_key(page)
    out = ['<h2 id="claims">Claims</h2>']
    for g in page.groups:
        if not g.claims:
            continue
        up = f'<a class="up" href="#{g.anchor}">its figures</a>' if g.kind == "figure" else ""
        out.append(f'<h3 id="{g.claims_anchor}">{esc(g.key)} {badges(counts(g.claims))}{up}</h3>')
        out.append(f'<table class="claims">{claims_table_head()}<tbody>'
                   + "".join(html_claim_row(c, by_key) for c in g.claims) + "</tbody></table>")
    return out


def html_picture(p: dict) -> str:
    settings = f'<br><span class="settings">Settings ({esc(p["job"])}): {esc(p["settings"])}</span>' \
        if p.get("settings") else ""
    return (f'<figure id="{picture_id(p)}"><a href="{esc(p["src"])}"><img src="{esc(p["src"])}" '
            f'alt="{esc(p["caption"][:80])}"></a><figcaption>{esc(p["caption"])} '
            f'<span class="note">({esc(p["src"])})</span>{settings}</figcaption></figure>')


def html_figure_group(g: Group) -> str:
    """A figure group: its heading (the anchor of the figure links), its pictures, the pictures that show it
    beside another figure; a figure named only by a claim says that no picture shows it."""
    back = f'<a class="up" href="#{g.claims_anchor}">its claims</a>' if g.claims else ""
    parts = [f'<h3 id="{g.anchor}">{esc(g.key)}{back}</h3>']
    if g.pictures:
        parts.append('<div class="pics">' + "".join(html_picture(p) for p in g.pictures) + "</div>")
    if g.also:
        parts.append('<p class="note">Also shown in: ' + ", ".join(
            f'<a href="#{picture_id(p)}">{esc(Path(p["file"]).name)} ({esc(p["job"])})</a>' for p in g.also) + "</p>")
    if not (g.pictures or g.also):
        parts.append('<p class="note">No picture of this figure in this run.</p>')
    wide = " wide" if len(g.pictures) > 1 else ""
    return f'<div class="figgroup{wide}">' + "".join(parts) + "</div>"


def html_figures(page: Page) -> list[str]:
    groups = [g for g in page.groups if g.kind != "section"]
    return ['<h2 id="figures">Figures</h2>', '<div class="figgroups">' + "".join(map(html_figure_group, groups))
            + "</div>"]


def render_html(page: Page) -> str:
    """index.html: header, at a glance, failing claims, claims, figures, tables, run times."""
    body = html_header(page) + html_glance(page) + html_failing(page) + html_claims(page) + html_figures(page)
    body += ['<h2 id="tables">Tables</h2>', html_table(["table", "file"], page.tables)]
    body += ['<h2 id="runs">Run times</h2>'] + ([f"<p>Wall-time budget: {esc(page.timing)}</p>"] if page.timing else [])
    body += [html_table(*page.runs)]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + esc(page.title)
            + f"</title><style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


# --- checks ----------------------------------------------------------------------------------------------------

class _References(HTMLParser):
    """The ids, image sources and link targets of a page."""

    def __init__(self):
        super().__init__()
        self.ids, self.images, self.links = set(), [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "img" and "src" in a:
            self.images.append(a["src"])
        if tag == "a" and "href" in a:
            self.links.append(a["href"])


def references(text: str) -> _References:
    """The ids, <img src> and <a href> of an HTML text."""
    r = _References()
    r.feed(text)
    return r


def unresolved(text: str, root: str | Path) -> list[str]:
    """The <img src> and <a href> of a page that point nowhere: a '#name' with no element of that id, a relative
    path with no file (or folder) under `root`, any absolute URL (the page uses none)."""
    r, root, bad = references(text), Path(root), []
    for kind, target in [("img", s) for s in r.images] + [("a", h) for h in r.links]:
        parts = urlsplit(target)
        if parts.scheme or parts.netloc:
            bad.append(f"{kind} {target}: external")
        elif not parts.path:
            if parts.fragment not in r.ids:
                bad.append(f"{kind} {target}: no such id")
        elif not (root / unquote(parts.path)).exists():
            bad.append(f"{kind} {target}: no such file")
    return bad


def chromium() -> str | None:
    """The Chromium executable on PATH, if any."""
    return next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)


def chromium_command(exe: str, *args: str) -> list[str]:
    return [exe, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars", "--no-first-run",
            "--allow-file-access-from-files", *args]


def screenshot(page_file: str | Path, png: str | Path, width: int = 1400, height: int = 1600,
               timeout: float = 120.0) -> Path | None:
    """A PNG of the top of a page (width x height pixels) by headless Chromium; None without Chromium or when it
    fails (the page is unaffected)."""
    exe, png = chromium(), Path(png)
    if exe is None:
        return None
    png.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory() as profile:
        try:
            subprocess.run(chromium_command(exe, f"--user-data-dir={profile}", f"--window-size={width},{height}",
                                            f"--screenshot={png.resolve()}", Path(page_file).resolve().as_uri()),
                           capture_output=True, timeout=timeout)
        except (OSError, subprocess.TimeoutExpired):
            return None
    return png if png.is_file() and png.stat().st_size > 0 else None


#: Run in the browser once the page has loaded: every image decoded (naturalWidth > 0), every '#' link's id
#: present, every other link fetched (a file:// request fails for a missing file); the result is written into
#: the page as JSON in <pre id="page-check">.
CHECK_SCRIPT = """<script>
window.addEventListener("load", function () {
  var bad = [], imgs = document.images, links = document.querySelectorAll("a[href]");
  for (var i = 0; i < imgs.length; i++)
    if (!(imgs[i].complete && imgs[i].naturalWidth > 0)) bad.push("img " + imgs[i].getAttribute("src"));
  for (var j = 0; j < links.length; j++) {
    var h = links[j].getAttribute("href");
    if (h.charAt(0) === "#") { if (!document.getElementById(h.slice(1))) bad.push("a " + h + ": no such id"); continue; }
    try { var x = new XMLHttpRequest(); x.open("GET", links[j].href, false); x.send();
          if (x.status !== 0 && x.status !== 200) bad.push("a " + h + ": status " + x.status); }
    catch (e) { bad.push("a " + h + ": " + e.name); }
  }
  var out = document.createElement("pre"); out.id = "page-check";
  out.textContent = JSON.stringify({images: imgs.length, links: links.length, bad: bad});
  document.body.appendChild(out);
});
</script>"""


def browser_check(page_file: str | Path, timeout: float = 180.0) -> dict:
    """Load a page in headless Chromium with CHECK_SCRIPT added (a copy beside it, so that its relative links
    resolve as the page's) and return {images, links, bad}: the number of images and links and those that did not
    load. Raises RuntimeError without Chromium or when the check result is missing from the dumped DOM."""
    exe, page_file = chromium(), Path(page_file)
    if exe is None:
        raise RuntimeError("chromium is not installed")
    copy = page_file.with_name(f".check-{page_file.name}")
    copy.write_text(page_file.read_text().replace("</body>", CHECK_SCRIPT + "</body>"))
    try:
        with tempfile.TemporaryDirectory() as profile:
            dom = subprocess.run(chromium_command(exe, f"--user-data-dir={profile}", "--virtual-time-budget=20000",
                                                  "--dump-dom", copy.resolve().as_uri()),
                                 capture_output=True, text=True, timeout=timeout).stdout
    finally:
        copy.unlink(missing_ok=True)
    m = re.search(r'<pre id="page-check">(.*?)</pre>', dom, re.S)
    if not m:
        raise RuntimeError(f"no check result in the page Chromium dumped ({len(dom)} characters)")
    return json.loads(html.unescape(m.group(1)))
