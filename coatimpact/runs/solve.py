"""One FEM run from a case and its settings: the sizes resolved by the sizing rule, then handed to the solver.

The solvers take their discretisation as given (fem.dynamic.solve_impact, fem.static.solve_indentation); these two
resolve it first (meshing.sizing.impact_discretisation, static_discretisation), as a sweep point does
(`coatimpact.runs.sweep.SweepPoint`), for a script, a test or `coatimpact fem-check`:

    run = run_impact(case, DynamicSettings(contact_size=4e-5, steps_per_contact=100))
"""
from __future__ import annotations

from coatimpact.meshing.sizing import impact_discretisation, static_discretisation


def run_impact(case, settings, **options):
    """fem.dynamic.solve_impact(case, settings, impact_discretisation(case, settings), **options): an ImpactRun."""
    from coatimpact.fem.dynamic import solve_impact
    return solve_impact(case, settings, impact_discretisation(case, settings), **options)


def run_indentation(case, settings, **options):
    """fem.static.solve_indentation(case, settings, static_discretisation(case, settings), **options): an
    IndentationResult."""
    from coatimpact.fem.static import solve_indentation
    return solve_indentation(case, settings, static_discretisation(case, settings), **options)


def setup_impact(case, settings):
    """fem.dynamic.Impact(case, settings, impact_discretisation(case, settings)): the case set up for an impact,
    not yet run (its equations, contact and step solver)."""
    from coatimpact.fem.dynamic import Impact
    return Impact(case, settings, impact_discretisation(case, settings))


def setup_indentation(case, settings, comm=None):
    """fem.static.Indentation(case, settings, static_discretisation(case, settings), comm): the case set up for an
    indentation, not yet loaded."""
    from coatimpact.fem.static import Indentation
    return Indentation(case, settings, static_discretisation(case, settings), comm)
