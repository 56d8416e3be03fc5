"""The default output folders that name a film model: one rule for verify-fig4's folder (`fig4_out`), which the
Makefile's `make verify-fig4` (through `coatimpact verify-fig4` without `--out`) and the lambda sweep's seeds
(verification.studies.lambda_sweep.default_seeds) both use, and for the lambda sweep's own folder (`model_suffix`).

The output folders of `make reproduce`'s jobs (verification.registry) follow one of three rules: `job_folder`
(<root>/<name> at the default preset, <root>/<name>-<preset> at any other: the studies and unified),
`quick_folder` (<root>/<name>, '-quick' at any preset but default: verify-fig4, as fig4_out) and `shared_folder`
(<root>/<name> at every preset: the job's files name the preset themselves, e.g. calibration's summary_quick.json).

A film model other than small strain with the paraboloid gap (the default, DEFAULT_MODEL) is named in the folder:
results/fig4[-quick][-<kinematics>-<gap>][-side-by-side], e.g. results/fig4-quick-neo-hookean-sphere.
"""
from __future__ import annotations

from pathlib import Path

#: (kinematics, gap) of the folders that do not name their film model.
DEFAULT_MODEL = ("small", "paraboloid")


def model_suffix(kinematics: str, gap: str) -> str:
    """'' for the default film model (DEFAULT_MODEL), '-<kinematics>-<gap>' for any other."""
    if not (kinematics and gap):
        raise ValueError(f"kinematics and gap must be non-empty, got {kinematics!r}, {gap!r}")
    return "" if (kinematics, gap) == DEFAULT_MODEL else f"-{kinematics}-{gap}"


def fig4_out(quick: bool, kinematics: str = DEFAULT_MODEL[0], gap: str = DEFAULT_MODEL[1],
             side_by_side: bool = False, root: str | Path = "results") -> Path:
    """verify-fig4's default output folder: <root>/fig4, '-quick' for the quick preset, the film model's
    model_suffix, '-side-by-side' with the side-by-side finite-strain runs."""
    return Path(root) / ("fig4" + ("-quick" if quick else "") + model_suffix(kinematics, gap)
                         + ("-side-by-side" if side_by_side else ""))


def job_folder(name: str, preset: str, root: str | Path = "results") -> Path:
    """<root>/<name> at the default preset, <root>/<name>-<preset> at any other (a study's and unified's folder)."""
    return Path(root) / (name if preset == "default" else f"{name}-{preset}")


def quick_folder(name: str, preset: str, root: str | Path = "results") -> Path:
    """<root>/<name> at the default preset, <root>/<name>-quick at any other (a job with a quick switch and no
    presets: verify-fig4's folder is fig4_out(preset != 'default', root=root))."""
    return Path(root) / (name if preset == "default" else f"{name}-quick")


def shared_folder(name: str, preset: str, root: str | Path = "results") -> Path:
    """<root>/<name> at every preset (a job whose files name their preset: calibration, the analytic figures)."""
    return Path(root) / name
