"""Each figure of the paper is drawn in one place: verification.figures.FIGURES names one function per paper
figure, and every function of the package that saves a picture of a paper figure is that figure's function or
refers to it (calls it, or hands it on).

The check reads the sources with `ast` (no import, so no FEM stack): a function "saves a picture" when it calls
`save` (coatimpact.runs.text.save) or `.savefig`; the pictures it saves are the string constants of its body
that are a picture's name, `fig<figures>[_<tag>][.png]` ("fig7", "fig7_fem", "fig7_8_10_fem", "figA5_fem",
"fig8b_ham1": Figs. 7; 7; 7, 8, 10; A5; 8(b)). A figure number without its panel ("8" of "fig7_8_10_fem")
stands for any panel's function.
"""
import ast
import re
from pathlib import Path

import pytest

from coatimpact.verification.figures import FIGURES

ROOT = Path(__file__).resolve().parents[1]
#: The folders of the package (pyproject.toml's package-dir) whose modules draw.
DRAWING_FOLDERS = ("verification", "calibration", "coatimpact", "analytic", "meshing", "calculix", "fem")
PICTURE = re.compile(r"^fig(A?\d+[a-z]?(?:_A?\d+[a-z]?)*)(?:_[a-z]\w*)?(?:\.png)?$")
FIGURE_KEY = re.compile(r"^Fig\. (A?\d+)(?:\(([a-z])\))?$")


def source_of(dotted: str) -> tuple[Path, str]:
    """('verification.figures.draw_fig7') -> (the module's file, the function's name)."""
    module, name = dotted.rsplit(".", 1)
    return ROOT / (module.replace(".", "/") + ".py"), name


def top_functions(path: Path) -> list[ast.FunctionDef]:
    """The module-level functions and class methods of a file (a nested function belongs to its outer one)."""
    tree = ast.parse(path.read_text(), str(path))
    out = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        out += [n for n in cls.body if isinstance(n, ast.FunctionDef)]
    return out


def saves(fn: ast.FunctionDef) -> bool:
    for node in ast.walk(fn):
        if isinstance(node, ast.Call):
            f = node.func
            if (isinstance(f, ast.Name) and f.id == "save") or (isinstance(f, ast.Attribute) and f.attr == "savefig"):
                return True
    return False


def keys_of(fn: ast.FunctionDef) -> set[int]:
    """The ids of the constants that are keys, not file names: a subscript's, a dict literal's, and the argument
    of .get / .pop / .setdefault."""
    keys = {id(n.slice) for n in ast.walk(fn) if isinstance(n, ast.Subscript)}
    keys |= {id(k) for n in ast.walk(fn) if isinstance(n, ast.Dict) for k in n.keys if k is not None}
    keys |= {id(a) for n in ast.walk(fn) if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)
             and n.func.attr in ("get", "pop", "setdefault") for a in n.args[:1]}
    return keys


def pictures(fn: ast.FunctionDef) -> set[str]:
    """The paper figures ('7', '8b', 'A5') of the picture names among the function's string constants (keys_of
    are not file names)."""
    keys = keys_of(fn)
    out = set()
    for node in ast.walk(fn):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in keys:
            m = PICTURE.match(node.value)
            if m:
                out |= set(m.group(1).split("_"))
    return out


def names_used(fn: ast.FunctionDef) -> set[str]:
    return ({n.id for n in ast.walk(fn) if isinstance(n, ast.Name)}
            | {n.attr for n in ast.walk(fn) if isinstance(n, ast.Attribute)})


def registered(figure: str) -> dict[str, str]:
    """The FIGURES entries a picture's figure ('7', '8', '8b') stands for: key -> function."""
    number, panel = re.match(r"^(A?\d+)([a-z]?)$", figure).groups()
    out = {}
    for key, dotted in FIGURES.items():
        n, p = FIGURE_KEY.match(key).groups()
        if n == number and (not panel or p == panel):
            out[key] = dotted
    return out


def package_modules() -> list[Path]:
    return sorted(p for folder in DRAWING_FOLDERS for p in (ROOT / folder).rglob("*.py"))


def test_the_registry_names_one_existing_function_per_paper_figure():
    assert {"Fig. 4", "Fig. 7", "Fig. 8(b)", "Fig. 10", "Fig. A5", "Fig. A6", "Fig. A7"} <= set(FIGURES)
    bad = []
    for key, dotted in FIGURES.items():
        assert FIGURE_KEY.match(key), key
        path, name = source_of(dotted)
        if not path.exists() or name not in {f.name for f in top_functions(path)}:
            bad.append(f"{key}: no function {name} in {path.relative_to(ROOT)}")
    assert not bad, "\n".join(bad)


def test_every_drawing_function_of_the_figures_module_is_registered():
    path = ROOT / "verification" / "figures.py"
    draws = {f.name for f in top_functions(path) if f.name.startswith("draw_")}
    assert draws == {source_of(d)[1] for d in FIGURES.values() if d.startswith("verification.figures.")}


def test_the_scan_finds_the_pictures_of_the_paper_figures():
    found = {}
    for path in package_modules():
        for fn in top_functions(path):
            if saves(fn):
                found[f"{path.relative_to(ROOT).as_posix()}:{fn.name}"] = pictures(fn)
    assert found["verification/fig4_figures.py:plot_fig7_8_10"] == {"7", "8", "10"}
    assert found["verification/studies/lambda_sweep.py:plot"] == {"7", "10", "A6", "A7"}
    assert found["verification/figures_analytic.py:figA6_A7_7_10"] == {"A6", "A7", "7", "10"}
    assert found["verification/studies/fig8a.py:plot"] == {"8a", "8b"}


@pytest.mark.parametrize("path", package_modules(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_picture_of_a_paper_figure_is_drawn_by_its_registered_function(path):
    bad = []
    for fn in top_functions(path):
        if not saves(fn):
            continue
        for figure in sorted(pictures(fn)):
            entries = registered(figure)
            if not entries:
                bad.append(f"{fn.name} saves a picture of Fig. {figure}, which has no drawing function in FIGURES")
                continue
            own = any(source_of(d) == (path, fn.name) for d in entries.values())
            if not own and not {source_of(d)[1] for d in entries.values()} & names_used(fn):
                bad.append(f"{fn.name} saves a picture of Fig. {figure} without its drawing function "
                           f"({', '.join(entries.values())})")
    assert not bad, f"{path.relative_to(ROOT)}:\n" + "\n".join(bad)


def test_a_function_that_draws_fig7_by_hand_is_found(tmp_path):
    # the check on a module that plots Fig. 7 itself, and on one that hands the drawing to draw_fig7
    by_hand = ast.parse("def plot(out):\n    ax.plot(lam, it)\n    save(fig, out, 'fig7_mine')\n").body[0]
    handed = ast.parse("def plot(out):\n    draw_fig7(ax, panel)\n    save(fig, out, 'fig7_mine')\n").body[0]
    for fn, ok in ((by_hand, False), (handed, True)):
        assert saves(fn) and pictures(fn) == {"7"}
        assert bool({source_of(d)[1] for d in registered("7").values()} & names_used(fn)) is ok
