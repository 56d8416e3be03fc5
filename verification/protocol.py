"""The one shape of a job of `make reproduce`: the `Study` protocol, and `Entry`, the record every job of the
registry (verification.registry) is.

A job declares, as data: its name, its one-line description (`about`, `coatimpact study --help`), the `coatimpact`
subcommand that runs it and that subcommand's options for a preset, its output folder for a preset (one of the
rules of verification.folders), its summary file there (coatimpact.runs.summary: its figures and claim rows, the
one file verification.reproduce reads), the presets it has a run of its own at (`make reproduce` at any other
preset leaves it out unless named with --jobs), its expected wall time per preset (the ETA and the run-time
table) and its inputs from earlier jobs (`Reads`: which option takes which of their outputs). Its figures,
claims and report stay in its own module; the job writes them and names them in its summary file.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, runtime_checkable

from coatimpact.meshing.sizing import LADDERS
from coatimpact.runs.summary import SUMMARY_FILE
from coatimpact.verification.folders import job_folder

#: Every preset of the project, in LADDERS' order (coarse: the tests', quick: `make reproduce QUICK=1`, default).
PRESETS = tuple(LADDERS)
#: An option token of `Entry.options`: `--quick` at every preset but default, nothing at default.
QUICK = "{quick}"
#: The options of a study (`coatimpact study NAME`): its preset and workers.
STUDY_OPTIONS = ("--preset", "{preset}", "--workers", "{workers}")
#: The options of a job whose command has a quick switch instead of presets (calibrate, verify-fig4, unified).
QUICK_OPTIONS = (QUICK, "--workers", "{workers}")


@runtime_checkable
class Study(Protocol):
    """What every job of `make reproduce` provides (verification.registry's entries; tests/test_registry.py).

    name        the job's name (its log file, `--jobs`, the page's run table);
    about       what it measures, one line (`coatimpact study --help` for a study);
    subcommand  the `coatimpact` subcommand that runs it, e.g. ("study", "fig6") or ("calibrate",);
    presets     the presets it has a run of its own at (`make reproduce --preset P` runs it only if P is one);
    expected    its expected wall time [s] per preset it may run at (every preset in `presets`, and possibly more);
    left_out    why `make reproduce` leaves it out ('' when it runs; a left-out study runs alone);
    out         its output folder for a preset under a results folder;
    summary_name  its summary file's name in that folder for a preset;
    inputs      the outputs of earlier jobs it reads at a preset: {'<job>' or '<job>/<file>': path};
    arguments   its command's options after `--out` at a preset, with `inputs` given to the options that take them;
    command     the subcommand, `--out OUT` and the arguments, as `coatimpact` takes them.
    """
    name: str
    about: str
    subcommand: tuple[str, ...]
    presets: tuple[str, ...]
    expected: Mapping[str, float]
    left_out: str

    def out(self, preset: str, results: Path) -> Path: ...

    def summary_name(self, preset: str) -> str: ...

    def inputs(self, preset: str, results: Path) -> dict[str, Path]: ...

    def arguments(self, preset: str, workers: int, inputs: Mapping[str, Path]) -> list[str]: ...

    def command(self, preset: str, results: Path, workers: int) -> list[str]: ...


@dataclass(frozen=True)
class Reads:
    """One input of a job: the output of an earlier job (`source`, its folder joined with `path`) that the option
    `option` takes, at the presets `presets` only."""
    option: str
    source: Study
    path: str = ""
    presets: tuple[str, ...] = PRESETS

    @property
    def key(self) -> str:
        """The input's name: '<job>' for the other job's folder, '<job>/<path>' for a file or folder in it."""
        return f"{self.source.name}/{self.path}" if self.path else self.source.name

    def where(self, preset: str, results: Path) -> Path:
        """The input's path at a preset: the other job's output folder at that preset, joined with `path`."""
        folder = self.source.out(preset, results)
        return folder / self.path if self.path else folder


def expand(options: tuple[str, ...], preset: str, workers: int) -> list[str]:
    """The options at a preset: QUICK becomes `--quick` (or nothing at default), `{preset}` and `{workers}` their
    values."""
    out = []
    for token in options:
        if token == QUICK:
            out += ["--quick"] if preset != "default" else []
        else:
            out.append(token.format(preset=preset, workers=workers))
    return out


@dataclass(frozen=True)
class Entry:
    """One job of the registry, a `Study`: its declarations (the fields) and what follows from them (the methods).

    `folder(name, preset, results)` is its output-folder rule (verification.folders); `options` its command's
    options before its inputs (tokens for `expand`); `reads` its inputs from earlier jobs, in the order their
    options follow; `summaries` the summary file's name at the presets where it is not SUMMARY_FILE."""
    name: str
    about: str
    subcommand: tuple[str, ...]
    expected: Mapping[str, float]
    presets: tuple[str, ...] = PRESETS
    options: tuple[str, ...] = STUDY_OPTIONS
    reads: tuple[Reads, ...] = ()
    folder: Callable[[str, str, Path], Path] = job_folder
    summaries: Mapping[str, str] = field(default_factory=dict)
    left_out: str = ""

    def out(self, preset: str, results: Path) -> Path:
        """Its output folder at a preset under `results` (its folder rule)."""
        return self.folder(self.name, preset, Path(results))

    def summary_name(self, preset: str) -> str:
        """Its summary file's name in its output folder at a preset."""
        return self.summaries.get(preset, SUMMARY_FILE)

    def inputs(self, preset: str, results: Path) -> dict[str, Path]:
        """The earlier jobs' outputs it reads at a preset: {Reads.key: path}."""
        return {r.key: r.where(preset, Path(results)) for r in self.reads if preset in r.presets}

    def arguments(self, preset: str, workers: int, inputs: Mapping[str, Path]) -> list[str]:
        """Its options at a preset, then each input of that preset after the option that takes it."""
        args = expand(self.options, preset, workers)
        for r in self.reads:
            if r.key in inputs:
                args += [r.option, str(inputs[r.key])]
        return args

    def command(self, preset: str, results: Path, workers: int) -> list[str]:
        """`<subcommand> --out OUT <arguments>`: what `coatimpact` is given to run it at a preset."""
        return [*self.subcommand, "--out", str(self.out(preset, results)),
                *self.arguments(preset, workers, self.inputs(preset, results))]


def study(name: str, about: str, expected: Mapping[str, float], reads: tuple[Reads, ...] = (),
          left_out: str = "") -> Entry:
    """A study of verification.studies: `coatimpact study NAME --preset P --workers N` into results/<name>[-P]."""
    return Entry(name, about, ("study", name), expected, reads=reads, left_out=left_out)


def is_study(entry: Study) -> bool:
    """Whether the job is one of the studies (`coatimpact study NAME`, a module of verification.studies)."""
    return entry.subcommand[0] == "study"
