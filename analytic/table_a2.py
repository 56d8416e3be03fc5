"""Table A2 of the paper: plate half thickness h2 and V0 for each printed lambda,
with Table A1 materials, R = 0.9 mm, 2h1 = 0.1 mm (Appendix A1)."""
from __future__ import annotations

from .case import table_a1_case
from .contact import contact_gamma
from .plate import dissipation_factor_eq19

#: (printed lambda, h2 [mm], V0 [m/s]), Table A2.
TABLE_A2 = (
    (0.05, 0.8, 10.277), (0.10, 0.6, 14.923), (0.15, 0.4, 4.597), (0.20, 0.4, 10.896),
    (0.25, 0.4, 21.281), (0.30, 0.3, 36.773), (0.35, 0.3, 10.798), (0.40, 0.3, 16.118),
    (0.45, 0.3, 22.949), (0.50, 0.3, 31.480), (0.55, 0.3, 41.900), (0.60, 0.3, 54.398),
    (0.65, 0.25, 23.871), (0.70, 0.25, 29.814), (0.75, 0.25, 36.670), (0.80, 0.25, 44.504),
    (0.85, 0.25, 53.381), (0.90, 0.25, 63.367), (0.95, 0.22, 35.464), (1.00, 0.22, 41.364),
    (1.05, 0.22, 47.884), (1.10, 0.22, 55.056), (1.15, 0.22, 62.909), (1.20, 0.22, 71.477),
)


def table_a2_case(printed_lambda: float):
    """The CoatedPlateCase of the Table A2 row with this printed lambda."""
    for lam, h2_mm, v0 in TABLE_A2:
        if abs(lam - printed_lambda) < 1e-9:
            return table_a1_case(h2_mm * 1e-3, v0)
    raise ValueError(f"no Table A2 row with lambda = {printed_lambda}; rows: {[r[0] for r in TABLE_A2]}")


def table_a2_check() -> list[dict]:
    """lambda of Eq. (19) recomputed for each row next to the printed one.

    Two recomputations per row: with the package's gamma = gamma1 gamma2 (Eqs. 3, 63, 64) and with gamma = 1.
    A row is flagged when neither, rounded to the table's two printed decimals, gives the printed lambda.
    """
    rows = []
    for lam, h2_mm, v0 in TABLE_A2:
        case = table_a1_case(h2_mm * 1e-3, v0)
        ours = dissipation_factor_eq19(case)
        unit = dissipation_factor_eq19(case.with_(gamma=1.0))
        rows.append(dict(printed_lambda=lam, h2_mm=h2_mm, V0=v0, gamma=contact_gamma(case),
                         recomputed_lambda=ours, relative_difference=ours / lam - 1.0,
                         recomputed_lambda_gamma1=unit, relative_difference_gamma1=unit / lam - 1.0,
                         flagged=round(ours, 2) != lam and round(unit, 2) != lam))
    return rows


def table_a2_summary(rows=None) -> dict:
    """Computed statements about Table A2: which rows are off, and which gamma the others were computed with."""
    rows = table_a2_check() if rows is None else rows
    good = [r for r in rows if not r["flagged"]]
    ours = [abs(r["relative_difference"]) for r in good]
    unit = [abs(r["relative_difference_gamma1"]) for r in good]
    g = good[0]["gamma"] if good else float("nan")
    return dict(rows=len(rows), flagged=[r for r in rows if r["flagged"]], reproduced=len(good),
                max_dev_our_gamma=max(ours, default=float("nan")), max_dev_gamma_one=max(unit, default=float("nan")),
                gamma=g, gamma_cube_root_shift=g ** (1 / 3) - 1,
                used_gamma_one=bool(good) and max(unit) < min(ours))
