"""A job's report as data: a title and its named sections, and the one renderer to markdown (report.md).

Every job builds a `Report` (its title, its `Section`s in order) and writes `render(report)`; nothing looks up a
report line by its text: a section is placed by its name when the report is built (`Report.placed`). A section's
heading is drawn from its name: "##" (default) or "###" give a markdown heading "## name", "bold" the bold line
"**name:**", "" none (the name then only identifies the section: the text under the title, the wall time).
"""
from __future__ import annotations

from dataclasses import dataclass, field

#: The heading styles of a section (Section.heading).
HEADINGS = ("##", "###", "bold", "")


@dataclass(frozen=True)
class Section:
    """One named section of a report: its name, its markdown lines (after its heading) and its heading style."""
    name: str
    lines: tuple[str, ...] = ()
    heading: str = "##"

    def __post_init__(self):
        if self.heading not in HEADINGS:
            raise ValueError(f"section {self.name!r}: heading {self.heading!r} is not one of {HEADINGS}")
        object.__setattr__(self, "lines", tuple(self.lines))

    def markdown_lines(self) -> list[str]:
        """The section as markdown lines: its heading line and a blank line (if it has a heading), then its lines."""
        if self.heading == "bold":
            head = [f"**{self.name}:**", ""]
        elif self.heading:
            head = [f"{self.heading} {self.name}", ""]
        else:
            head = []
        return head + list(self.lines)


@dataclass(frozen=True)
class Report:
    """A job's report: its title (the "# title" line) and its sections, in order."""
    title: str
    sections: tuple[Section, ...] = field(default=())

    def __post_init__(self):
        object.__setattr__(self, "sections", tuple(s for s in self.sections if s is not None))

    def names(self) -> tuple[str, ...]:
        """The names of the sections, in order."""
        return tuple(s.name for s in self.sections)

    def section(self, name: str) -> Section:
        """The section named `name`."""
        for s in self.sections:
            if s.name == name:
                return s
        raise KeyError(f"no section {name!r}; sections: {list(self.names())}")

    def placed(self, sections, before: str | None = None, first: bool = False) -> "Report":
        """The report with `sections` added: before the section named `before`, first (right after the title) if
        `first`, else at the end."""
        new = tuple(s for s in sections if s is not None)
        if first:
            return Report(self.title, new + self.sections)
        if before is None:
            return Report(self.title, self.sections + new)
        at = self.names().index(before)
        return Report(self.title, self.sections[:at] + new + self.sections[at:])

    def markdown_lines(self) -> list[str]:
        """The report as markdown lines: "# title", a blank line, then every section's lines."""
        lines = [f"# {self.title}", ""]
        for s in self.sections:
            lines += s.markdown_lines()
        return lines


def render(report: Report) -> str:
    """The markdown text of `report` (report.md): its lines joined, ending in a newline."""
    return "\n".join(report.markdown_lines()) + "\n"
