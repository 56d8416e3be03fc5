"""No function of the package is longer than 60 lines or takes more than 8 parameters.

Every module of the package (each .py file below the folders pyproject.toml's package-dir maps into `coatimpact`:
coatimpact/, analytic/, meshing/, calculix/, fem/, calibration/, verification/; tests/ and bench/ are not in it) is
parsed with `ast`. A function's length is counted from its `def` line to its last line, both included, so its
docstring, comments and blank lines inside count; decorators above the `def` do not. A nested function counts in its
outer function's length and is checked on its own as well. Its parameters are all it names: positional-only,
positional, keyword-only, `*args` and `**kwargs`, less a leading `self` or `cls`.
"""
import ast
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 60
MAX_PARAMETERS = 8


def module_files(root: Path = ROOT) -> list[Path]:
    """Every .py file below the folders of pyproject.toml's package-dir, sorted."""
    dirs = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
    return sorted({p for folder in dirs.values() for p in (root / folder).rglob("*.py")})


def parameter_count(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """How many parameters `fn` names, `*args` and `**kwargs` included, a leading `self` or `cls` not."""
    a = fn.args
    names = [p.arg for p in a.posonlyargs + a.args]
    count = len(names) + len(a.kwonlyargs) + (a.vararg is not None) + (a.kwarg is not None)
    return count - (names[:1] in (["self"], ["cls"]))


def offenders(root: Path = ROOT) -> list[str]:
    """One line per function over either limit: `file:line name: N lines, M parameters`."""
    out = []
    for path in module_files(root):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            lines, params = node.end_lineno - node.lineno + 1, parameter_count(node)
            if lines > MAX_LINES or params > MAX_PARAMETERS:
                out.append(f"{path.relative_to(root).as_posix()}:{node.lineno} {node.name}: "
                           f"{lines} lines, {params} parameters")
    return out


def test_the_scan_sees_the_package():
    files = {p.relative_to(ROOT).as_posix() for p in module_files()}
    assert {"fem/condensed.py", "coatimpact/runs/store.py", "verification/studies/fig6.py"} <= files
    assert not any(f.startswith(("tests/", "bench/")) for f in files)


def test_parameter_count():
    tree = ast.parse("class C:\n def m(self, a, /, b, *c, d, **e): pass\n"
                     " @classmethod\n def k(cls, a): pass\ndef f(x, y=1): pass\n")
    counts = {n.name: parameter_count(n) for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert counts == {"m": 5, "k": 1, "f": 2}


def test_no_long_function_and_none_with_many_parameters():
    found = offenders()
    assert not found, (f"{len(found)} functions over {MAX_LINES} lines or {MAX_PARAMETERS} parameters "
                       "(split them into helpers, group parameters in a dataclass):\n" + "\n".join(found))
