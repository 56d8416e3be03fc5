"""The errors raised on the FEM paths are short: a message a person reads, never an expression's repr.

A non-converged solve raises ConvergenceError with its diagnostics (residuals, tolerance, iterations, the case and
settings); nothing in it, nor in the exceptions chained to it, may grow with the size of a UFL expression or of
the mesh. Each solve below is forced not to converge (one Newton iteration, no bisection).
"""
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.analytic.table_a2 import table_a2_case
from coatimpact.calibration.cases import static_case
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.runs.solve import run_impact
from coatimpact.fem.errors import ConvergenceError
from coatimpact.fem.static import StaticSettings
from coatimpact.runs.solve import run_indentation

pytestmark = pytest.mark.fem

#: A message of a few lines: residual histories and the settings' repr fit; an expression's repr does not.
MAX_MESSAGE = 2000
#: Names of UFL classes whose appearance would mean an expression was formatted into the message.
UFL_NAMES = ("ComponentTensor(", "Indexed(", "Coefficient(", "ListTensor(", "SpatialCoordinate(", "Argument(")


def assert_short(exc: BaseException) -> None:
    chain, e = [], exc
    while e is not None and len(chain) < 10:
        chain.append(e)
        e = e.__cause__ or e.__context__
    for e in chain:
        text = str(e)
        assert len(text) < MAX_MESSAGE, f"{type(e).__name__} message of {len(text)} characters"
        assert not any(name in text for name in UFL_NAMES), text[:300]


@pytest.mark.parametrize("contact", ["gauss", "nodal"])
def test_non_converged_static_solve_has_a_short_message(contact):
    s = StaticSettings(contact=contact, contact_size=4e-5, load_steps=1, max_newton=1, max_bisections=0)
    with pytest.raises(ConvergenceError) as err:
        run_indentation(static_case(18, 9), s)
    assert "did not" in str(err.value)
    assert_short(err.value)


def test_non_converged_impact_step_has_a_short_message():
    s = DynamicSettings(contact_size=4e-5, steps_per_contact=100, max_newton=1)
    with pytest.raises(ConvergenceError) as err:
        run_impact(table_a2_case(0.6), s)
    assert "did not" in str(err.value) or "non-finite" in str(err.value)
    assert_short(err.value)


def test_every_form_is_compiled_with_the_projects_jit_options():
    # fem.forms.compile_form / compile_expression / compiling are the only ways to the JIT in the solver code and
    # in the tests: a bare dolfinx.fem.form would wait FFCx's default 10 s for a form another process is compiling
    # (a sweep's workers, or the test processes, on a cold cache) and fail the case; outside the cache folder's
    # lock a compilation killed half-way would block every later process needing that form, and a compilation
    # beside a locked one can have its placeholder moved aside as stale under it
    import ast
    from pathlib import Path

    from coatimpact.fem.forms import JIT_OPTIONS, jit_options
    root = Path(__file__).resolve().parents[1]

    def locked(tree) -> set[int]:
        """ids of the nodes inside a `with compiling(...) as options:` block."""
        inside = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.With) and any(
                    isinstance(i.context_expr, ast.Call) and getattr(i.context_expr.func, "id", "") == "compiling"
                    for i in node.items):
                inside |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
        return inside

    def bare(call: ast.Call, inside: set[int]) -> bool:
        f = call.func
        if isinstance(f, ast.Attribute) and f.attr in ("form", "Expression") and isinstance(f.value, ast.Name):
            return f.value.id == "fem"
        name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
        return name in ("NonlinearProblem", "LinearProblem") and (
            id(call) not in inside or not any(k.arg == "jit_options" for k in call.keywords))

    offenders = []
    for folder in ("fem", "meshing", "calibration", "verification", "tests", "bench"):
        for p in sorted((root / folder).rglob("*.py")):
            if p.name != "forms.py":
                tree = ast.parse(p.read_text())
                inside = locked(tree)
                offenders += [f"{p.relative_to(root)}:{node.lineno}" for node in ast.walk(tree)
                              if isinstance(node, ast.Call) and bare(node, inside)]
    assert not offenders, offenders
    assert JIT_OPTIONS["timeout"] >= 60 and jit_options({"cache_dir": "x"}) == {**JIT_OPTIONS, "cache_dir": "x"}
