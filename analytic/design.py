"""Which impacts to run to identify a film: the design of the experiment that analytic.identify evaluates.

A lab drops a known sphere on the coated plate at velocities it chooses and measures, at each impact, some of the
contact duration t_t, the restitution e, the peak force F_m (and the depth d_m), each with its instrument's standard
uncertainty (`Instrument`); analytic.identify then gives the film's thickness 2h1 and modulus E1 with their
intervals. One impact hardly tells the two apart; which impacts, and which quantities, give the narrowest interval?
Before the test the film is only known to lie in a prior box [2h1_lo, 2h1_hi] x [E1_lo, E1_hi] (`Prior`), so a
design is judged over all of it:

1. The prior samples theta_s (s = 1..S): a log grid of `samples` points per axis over the box (with 3: its corners,
   the midpoints of its edges and its centre), and the box's geometric centre theta_c.
2. The candidate velocities: given, or `velocity_count` of them log-spaced over `velocity_span` = (a_lo, a_hi)
   times the critical velocity V_cr of Eq. (61) at the prior's centre (Hertz below, deep above; Section 3.5):

       V_k = V_cr(theta_c) a_lo^(1 - u_k) a_hi^u_k,   u_k = (k - 1)/(K - 1),  k = 1..K                    (D1)

3. At each sample and candidate velocity, the forward quantities q(x_s, V_k) of the forward model
   (analytic.forward.forward_model; the unified model by default) and their Jacobian in x = ln theta by forward
   differences of identify's step h = JACOBIAN_STEP (backward at the upper bound of the model's valid range, as
   identify's), 3 solves, each cached:

       J_s,k = d q / d x = [q(x_s + h e_j, V_k) - q(x_s, V_k)] / h,   j = 1 (ln 2h1), 2 (ln E1)              (D2)

   A candidate velocity at which the forward model raises, or at which d_m/(2h1) leaves the depth range of its law
   (an identification there would be an extrapolation: identify warns of it), at any sample is dropped, with a note.
4. Each measured row (a quantity by its instrument at V_k) has the variance of the noise plus, with `model_error`,
   that of the forward model's own error (Eq. I3 of analytic.identify; its M is diagonal here, since the rows of a
   design are distinct quantities or velocities):

       sigma^2 = s_inst^2 + s_model^2,   s_inst = sd |q| (a relative instrument) or sd (an absolute one)     (D3)

   s_model = analytic.model_error's sd at the case (theta_s, V_k) and its d_m/(2h1) (Eq. M1 there).
5. A design D is a set of n distinct candidate velocities with a non-empty subset Q of the instruments, each measured
   at every impact. Its expected covariance of x at theta_s is identify's Eq. I2 with the rows of D,

       C_x(D, theta_s) = ( sum_{k in D} sum_{q in Q} J_s,k,q^T J_s,k,q / sigma_s,k,q^2 )^(-1)                  (D4)

   and its criterion the worst, over the prior samples, of the sd of ln 2h1 (then of ln E1, to break ties):

       Phi(D) = max_s sqrt(C_x(D, theta_s)_11),   Phi_E(D) = max_s sqrt(C_x(D, theta_s)_22)                  (D5)

   A design whose information matrix is singular at a sample (det <= SINGULAR x the product of its diagonal) is not
   eligible. An added impact adds a positive semi-definite term to the sum of (D4): C_x, hence Phi, cannot grow.
6. For each number of impacts n, every combination of n candidate velocities with every subset of the instruments is
   evaluated (exhaustive search); among the designs whose Phi is within DESIGN_TOLERANCE of the best, the one with
   the fewest quantities is chosen (fewer instruments to set up), then the one of the smallest (Phi, Phi_E). Its
   expected interval at the confidence c is exp(x +- z sd), z = Phi_N^(-1)((1 + c)/2) (the normal quantile), whose
   half-width relative to the estimate (identify's Identification.relative_half_width) is

       w = (exp(z sd) - exp(-z sd)) / 2 = sinh(z sd)                                                         (D6)

Also computed, for the plot: Phi of one impact at each candidate velocity with all the instruments (defined where
they are at least two quantities that tell the unknowns apart), and Phi of every pair (V_a, V_b) with all the
instruments.

Limits: the covariance is the linearised one (Eq. I2 at each sample; where sd ln theta approaches the prior's width
the interval is no longer Gaussian in ln theta: identify's Monte Carlo check says by how much); the noise is Gaussian
and independent between impacts and quantities; the velocities are exact; the model's error is that of the
validation table analytic.model_error reads (analytic/data/validation_errors.json), taken at the k = 3 nearest
validated points, the worst of the table where the case lies outside them (noted).

The inputs are analytic.design_inputs', the table and figure analytic.design_text's.

Pure numpy/scipy; imports nothing from fem/ or verification/.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.stats import norm

from .case import CoatedPlateCase
from .design_inputs import DEFAULT_INSTRUMENTS, DesignOptions, Instrument, Prior, check_instruments
from .errors import number_text, range_text
from .forward import QUANTITIES, UNITS, UNKNOWNS, forward_model, parameter_bounds
from .jsonable import jsonable
from .identify import JACOBIAN_STEP, Measurement, check_known

#: A design whose criterion is within this fraction of the best of its number of impacts counts as good as the best;
#: of those the one with the fewest measured quantities is chosen (5 %: well below the change of sd between
#: neighbouring candidate velocities of the default grid, a factor 400^(1/12) = 1.65 apart).
DESIGN_TOLERANCE = 0.05
#: The recommended design: the fewest impacts whose worst sd of ln 2h1 is within this fraction of the best over the
#: numbers of impacts designed (an impact more must narrow the interval by more than a fifth to be worth running).
RECOMMEND_TOLERANCE = 0.2
#: An information matrix F is singular (the design cannot tell 2h1 from E1) when det F <= SINGULAR F_11 F_22, i.e.
#: the correlation of the two estimates exceeds 1 - 5e-13 (round-off level of the sums).
SINGULAR = 1e-12
#: The most (combinations x instrument subsets x prior samples) evaluated by the exhaustive search (~0.3 GB).
MAX_EVALUATIONS = 10_000_000


# --- the sensitivities ----------------------------------------------------------------------------------------

class _Forward:
    """The forward model at (2h1, E1, V0) on the known case, each solve cached."""

    def __init__(self, case: CoatedPlateCase, solve):
        self.case, self.solve, self.cache = case, solve, {}

    def case_at(self, film: dict, velocity: float) -> CoatedPlateCase:
        return self.case.with_(impact_velocity=float(velocity), **{u: float(film[u]) for u in UNKNOWNS})

    def __call__(self, film: dict, velocity: float) -> dict:
        key = (*(float(film[u]) for u in UNKNOWNS), float(velocity))
        if key not in self.cache:
            self.cache[key] = self.solve(self.case_at(film, velocity))
        return self.cache[key]


@dataclass
class _Rows:
    """At each prior sample s and kept velocity k: the forward values (S, K, 4, in QUANTITIES' order), the Jacobian
    d q / d ln theta (S, K, 4, 2) and the model's error sd (S, K, 4; zeros without it)."""
    values: np.ndarray
    jacobian: np.ndarray
    model_sd: np.ndarray


def _point(forward: _Forward, film: dict, velocity: float, upper: dict) -> tuple:
    """(q, J) at one sample and velocity (Eq. D2): J by forward differences in ln theta, backward at the upper
    bound of the valid range."""
    q0 = forward(film, velocity)
    cols = []
    for u in UNKNOWNS:
        h = JACOBIAN_STEP if math.log(film[u]) + JACOBIAN_STEP <= math.log(upper[u]) else -JACOBIAN_STEP
        q1 = forward({**film, u: film[u] * math.exp(h)}, velocity)
        cols.append([(q1[q] - q0[q]) / h for q in QUANTITIES])
    return np.array([q0[q] for q in QUANTITIES], float), np.array(cols, float).T


def _model_sd(forward: _Forward, film: dict, velocity: float, q: np.ndarray, options: DesignOptions) -> tuple:
    """(the model's error sd of each quantity at q (Eq. M1), extrapolated?)."""
    from .model_error import TABLE_SPREAD, model_error
    case = forward.case_at(film, velocity)
    me = model_error(case, options.model, options.error_table, depth_ratio=q[QUANTITIES.index("max_depth")]
                     / case.film_thickness, exclude=tuple(options.exclude),
                     spread=TABLE_SPREAD if options.fem_spread else None)
    return np.array([me.sd(name, v) for name, v in zip(QUANTITIES, q)], float), me.extrapolated


def _velocity_rows(forward: _Forward, points: tuple, velocity: float, ranges: dict, options: DesignOptions):
    """(values, jacobian, model_sd, notes) of one velocity at every sample, or (None, reason) when it is dropped."""
    upper = {u: parameter_bounds(forward.case, u, ranges)[1] for u in UNKNOWNS}
    lo, hi = ranges["depth_ratio"]
    out, outside = [], 0
    for film in points:
        where = f"at 2h1 = {number_text(film['film_thickness'])} m, E1 = {number_text(film['film_youngs_modulus'])} Pa"
        try:
            q, jac = _point(forward, film, velocity, upper)
        except (ValueError, RuntimeError, ArithmeticError) as exc:
            return None, f"V0 = {velocity:.4g} m/s dropped: the {options.model} model raised {where}: {exc}"
        ratio = q[QUANTITIES.index("max_depth")] / film["film_thickness"]
        if not lo <= ratio <= hi:
            return None, (f"V0 = {velocity:.4g} m/s dropped: d_m/(2h1) = {number_text(ratio)} {where} is outside the "
                          f"depth range {range_text((lo, hi))} of the {options.model} model's law")
        msd, extrapolated = _model_sd(forward, film, velocity, q, options) if options.model_error else (0 * q, False)
        outside += bool(extrapolated)
        out.append((q, jac, msd))
    notes = [f"V0 = {velocity:.4g} m/s: the model's error read outside the validated region (the worst of the "
             f"table) at {outside} of the {len(points)} prior samples"] if outside else []
    return tuple(np.array(a) for a in zip(*out)), notes


def _rows(forward: _Forward, points: tuple, velocities: tuple, ranges: dict, options: DesignOptions) -> tuple:
    """(_Rows over the kept velocities, the kept velocities, notes)."""
    kept, arrays, notes = [], [], []
    for v in velocities:
        rows, more = _velocity_rows(forward, points, v, ranges, options)
        if rows is None:
            notes.append(more)
            continue
        kept.append(v)
        arrays.append(rows)
        notes.extend(more)
    if not kept:
        return None, (), notes
    values, jac, msd = (np.stack([a[i] for a in arrays], axis=1) for i in range(3))
    return _Rows(values, jac, msd), tuple(kept), notes


def _information(rows: _Rows, instruments: tuple) -> tuple:
    """Per instrument i, the information J^T J / sigma^2 of its row (Eqs. D3, D4) and the model's part
    J^T J s_model^2 / sigma^4 (for the model's share of the variance): two arrays (S, K, I, 2, 2)."""
    info, model = [], []
    for inst in instruments:
        j = QUANTITIES.index(inst.quantity)
        noise = inst.sd * np.abs(rows.values[:, :, j]) if inst.relative else np.full(rows.values.shape[:2], inst.sd)
        var = noise ** 2 + rows.model_sd[:, :, j] ** 2
        outer = np.einsum("ska,skb->skab", rows.jacobian[:, :, j, :], rows.jacobian[:, :, j, :])
        info.append(outer / var[:, :, None, None])
        model.append(outer * (rows.model_sd[:, :, j] ** 2 / var ** 2)[:, :, None, None])
    return np.stack(info, axis=2), np.stack(model, axis=2)


def log_sd(info: np.ndarray) -> np.ndarray:
    """sd of (ln 2h1, ln E1) of the information matrices `info` (..., 2, 2) (Eq. D4: the square roots of the
    diagonal of the inverse), inf where singular (SINGULAR)."""
    a, b, c = info[..., 0, 0], info[..., 0, 1], info[..., 1, 1]
    det = a * c - b * b
    ok = np.isfinite(det) & (det > SINGULAR * a * c) & (a > 0) & (c > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.stack([np.sqrt(c / det), np.sqrt(a / det)], axis=-1)
    return np.where(ok[..., None], out, np.inf)


# --- the designs ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Design:
    """One design: its `velocities` [m/s] (ascending) and the `quantities` measured at each impact with their
    `instruments`; `worst_sd` {unknown: Phi of Eq. D5, the worst sd of ln theta over the prior samples}, `worst_at`
    (the sample where sd ln 2h1 is worst), `half_width` {unknown: Eq. D6 of worst_sd at the confidence},
    `centre_sd` {unknown: sd ln theta at the prior's centre}, `centre_covariance` (C_x there, Eq. D4, order 2h1, E1)
    and `model_share` {unknown: the share of its variance from the model's error at worst_at}."""
    velocities: tuple
    quantities: tuple
    instruments: tuple
    worst_sd: dict
    worst_at: dict
    half_width: dict
    centre_sd: dict
    centre_covariance: np.ndarray
    model_share: dict

    @property
    def impacts(self) -> int:
        return len(self.velocities)

    def as_dict(self) -> dict:
        return jsonable(dict(impacts=self.impacts, velocities=self.velocities, quantities=self.quantities,
                           instruments=[dict(quantity=i.quantity, sd=i.sd, relative=i.relative)
                                        for i in self.instruments],
                           worst_log_sd=self.worst_sd, worst_at=self.worst_at, relative_half_width=self.half_width,
                           centre_log_sd=self.centre_sd, centre_log_covariance=self.centre_covariance,
                           model_share=self.model_share))


def _subsets(count: int) -> list:
    """Every non-empty subset of range(count), as index tuples, by size."""
    return [s for n in range(1, count + 1) for s in itertools.combinations(range(count), n)]


def _choose(info_sub: np.ndarray, sizes: np.ndarray, n: int) -> tuple | None:
    """The chosen design of n impacts (step 6): (velocity indices, subset index), or None when none is eligible.
    info_sub: (S, K, M, 2, 2), the information of each instrument subset at each sample and velocity."""
    combos = np.array(list(itertools.combinations(range(info_sub.shape[1]), n)), int)
    worst = log_sd(info_sub[:, combos].sum(axis=2)).max(axis=0)           # (C, M, 2)
    phi = worst[..., 0]
    if not np.isfinite(phi).any():
        return None
    good = np.isfinite(phi) & (phi <= (1.0 + DESIGN_TOLERANCE) * phi[np.isfinite(phi)].min())
    fewest = good & (sizes[None, :] == sizes[good.any(axis=0)].min())
    c, m = np.nonzero(fewest)
    best = min(range(len(c)), key=lambda i: (phi[c[i], m[i]], worst[c[i], m[i], 1]))
    return tuple(int(k) for k in combos[c[best]]), int(m[best])


@dataclass(frozen=True)
class ExperimentDesign:
    """The designed experiment (`design_experiment`): the known `case`, the `prior`, the `instruments`, the
    `options`; `model_text` (the forward model), `critical_velocity` (V_cr of Eq. 61 at the prior's centre; None
    where Eq. 61 is not defined), `candidates` (the kept candidate velocities [m/s]), `samples` (the prior samples),
    `designs` {n: the chosen Design of n impacts}, `single_impact` (Phi of one impact at each candidate with all the
    instruments, nan where undefined), `pair_criterion` (K x K: Phi of each pair with all the instruments, nan on
    the diagonal), `notes` (dropped velocities, model errors read outside the validated region, designs not found)
    and `solves` (forward solves)."""
    case: CoatedPlateCase
    prior: Prior
    instruments: tuple
    options: DesignOptions
    model_text: str
    critical_velocity: float | None
    candidates: tuple
    samples: tuple
    designs: dict
    single_impact: np.ndarray
    pair_criterion: np.ndarray
    notes: tuple
    solves: int
    information: np.ndarray = field(repr=False, compare=False, default=None)
    model_information: np.ndarray = field(repr=False, compare=False, default=None)

    def design(self, impacts: int) -> Design:
        """The chosen design of `impacts` impacts (KeyError naming the numbers designed)."""
        if impacts not in self.designs:
            raise KeyError(f"no design of {impacts} impacts; designed: {', '.join(map(str, self.designs)) or 'none'}")
        return self.designs[impacts]

    @property
    def recommended(self) -> Design | None:
        """The design of the fewest impacts whose worst sd of ln 2h1 is within RECOMMEND_TOLERANCE of the best
        (None without a design)."""
        if not self.designs:
            return None
        best = min(d.worst_sd["film_thickness"] for d in self.designs.values())
        return min((d for d in self.designs.values()
                    if d.worst_sd["film_thickness"] <= (1 + RECOMMEND_TOLERANCE) * best), key=lambda d: d.impacts)

    def evaluate(self, velocities, quantities=None) -> Design:
        """Any design of candidate velocities (each within 1e-9 of a candidate) and quantities among the instruments'
        (None: all), evaluated as the chosen ones are (Eqs. D4-D6)."""
        idx = []
        for v in velocities:
            near = [k for k, c in enumerate(self.candidates) if math.isclose(v, c, rel_tol=1e-9)]
            if not near:
                listed = ", ".join(f"{c:.4g}" for c in self.candidates)
                raise ValueError(f"velocities: {v!r} m/s is not a candidate ({listed})")
            idx.append(near[0])
        names = [i.quantity for i in self.instruments]
        quantities = tuple(names if quantities is None else quantities)
        bad = [q for q in quantities if q not in names]
        if bad or not quantities or len(set(idx)) != len(idx):
            raise ValueError(f"a design is distinct candidate velocities and quantities among {', '.join(names)}; got "
                             f"velocities {list(velocities)}, quantities {list(quantities)}")
        return _design(self, tuple(sorted(set(idx))), tuple(names.index(q) for q in dict.fromkeys(quantities)))

    def as_dict(self) -> dict:
        o = self.options
        return jsonable(dict(
            case=self.case.as_dict(), prior=dict(film_thickness=self.prior.film_thickness,
                                                 film_youngs_modulus=self.prior.film_youngs_modulus,
                                                 samples=self.prior.samples),
            instruments=[dict(quantity=i.quantity, sd=i.sd, relative=i.relative) for i in self.instruments],
            options=dict(impacts=o.impacts, model=o.model, film_model=o.film_model, model_error=o.model_error,
                         fem_spread=o.fem_spread, exclude=o.exclude, confidence=o.confidence,
                         velocity_span=o.velocity_span,
                         design_tolerance=DESIGN_TOLERANCE),
            model=self.model_text, critical_velocity=self.critical_velocity, candidates=self.candidates,
            samples=self.samples, designs=[d.as_dict() for d in self.designs.values()],
            recommended=None if self.recommended is None else self.recommended.impacts,
            single_impact=dict(velocities=self.candidates, worst_log_sd_film_thickness=self.single_impact),
            pair_criterion=self.pair_criterion, notes=self.notes, solves=self.solves, method=method_text(self)))

def method_text(ed: ExperimentDesign) -> str:
    o = ed.options
    error = ("noise plus the forward model's measured error (analytic.model_error, Eq. M1"
             + (", with the FEM's code-to-code spread in quadrature, Eq. M3" if o.fem_spread else "")
             + ") in each row's variance (Eq. D3, identify's Eq. I3)" if o.model_error else "the measurement noise alone")
    return (f"expected covariance of (ln 2h1, ln E1) by identify's Eq. I2 at {len(ed.samples)} prior samples "
            f"({ed.prior.samples} per axis of a log grid over the prior, and its centre), forward model: "
            f"{ed.model_text}, Jacobian by forward differences (step {JACOBIAN_STEP:g}); variance: {error}; "
            f"criterion: the worst sd of ln 2h1 over the samples (then of ln E1); exhaustive search over the "
            f"{len(ed.candidates)} candidate velocities and the instrument subsets; of the designs within "
            f"{100 * DESIGN_TOLERANCE:g} % of the best, the fewest quantities; {ed.solves} forward solves")


def _design(ed: ExperimentDesign, velocity_idx: tuple, instrument_idx: tuple) -> Design:
    """The Design of those candidate velocities and instruments (Eqs. D4-D6)."""
    info = ed.information[:, list(velocity_idx)][:, :, list(instrument_idx)].sum(axis=(1, 2))          # (S, 2, 2)
    model = ed.model_information[:, list(velocity_idx)][:, :, list(instrument_idx)].sum(axis=(1, 2))
    sd = log_sd(info)
    s_worst = int(np.argmax(sd[:, 0]))
    centre = next(s for s, p in enumerate(ed.samples) if all(math.isclose(p[u], ed.prior.centre()[u], rel_tol=1e-12)
                                                            for u in UNKNOWNS))
    z = float(norm.ppf(0.5 + 0.5 * ed.options.confidence))
    worst = {u: float(sd[:, j].max()) for j, u in enumerate(UNKNOWNS)}
    finite = np.isfinite(sd[s_worst]).all() and np.isfinite(sd[centre]).all()
    cx = np.linalg.inv(info[centre]) if finite else np.full((2, 2), np.inf)
    if finite:
        cw = np.linalg.inv(info[s_worst])
        share = np.diag(cw @ model[s_worst] @ cw) / np.diag(cw)
    else:
        share = np.full(2, np.nan)
    return Design(velocities=tuple(ed.candidates[k] for k in velocity_idx),
                  quantities=tuple(ed.instruments[i].quantity for i in instrument_idx),
                  instruments=tuple(ed.instruments[i] for i in instrument_idx), worst_sd=worst,
                  worst_at=dict(ed.samples[s_worst]),
                  half_width={u: float(math.sinh(z * s)) if math.isfinite(s) else math.inf for u, s in worst.items()},
                  centre_sd={u: float(sd[centre, j]) for j, u in enumerate(UNKNOWNS)}, centre_covariance=cx,
                  model_share={u: float(s) for u, s in zip(UNKNOWNS, share)})


# --- the experiment -------------------------------------------------------------------------------------------

def check_prior(case: CoatedPlateCase, prior: Prior, ranges: dict, model: str) -> None:
    """ValueError naming the unknown when the prior box leaves the forward model's valid range (parameter_bounds),
    or the known film Poisson ratio lies outside it (identify's check_known)."""
    if not isinstance(prior, Prior):
        raise ValueError(f"prior must be a Prior (the film's ranges), got {type(prior).__name__}")
    check_known(case, UNKNOWNS, ranges, model)
    for u, ratio in zip(UNKNOWNS, ("R/(2h1)", "E2/E1")):
        blo, bhi = parameter_bounds(case, u, ranges)
        lo, hi = getattr(prior, u)
        if lo < blo * (1 - 1e-12) or hi > bhi * (1 + 1e-12):
            key = "radius_ratio" if u == "film_thickness" else "modulus_ratio"
            raise ValueError(f"prior {u}: the range {range_text((lo, hi))} {UNITS[u]} leaves the {model} model's "
                             f"valid range {range_text((blo, bhi))} {UNITS[u]} ({ratio} in "
                             f"{range_text(ranges[key])})")


def candidate_velocities(case: CoatedPlateCase, prior: Prior, options: DesignOptions) -> tuple:
    """(the candidate velocities (Eq. D1, or options.velocities), V_cr of Eq. 61 at the prior's centre or None)."""
    from .critical import critical_velocity_eq61
    centre = case.with_(impact_velocity=None, **prior.centre())
    try:
        v_cr = float(critical_velocity_eq61(centre))
    except ValueError as exc:
        if options.velocities is None:
            raise ValueError(f"velocities: V_cr (Eq. 61) is not defined at the prior's centre ({exc}); give the "
                             "candidate velocities") from None
        v_cr = None
    if options.velocities is not None:
        return options.velocities, v_cr
    lo, hi = options.velocity_span
    return tuple(float(v) for v in v_cr * np.geomspace(lo, hi, options.velocity_count)), v_cr


def _check_impacts(options: DesignOptions, count: int, dropped: bool, sizes: int) -> None:
    """ValueError naming `impacts` when a number of impacts exceeds the candidates, or the search would be too
    large (MAX_EVALUATIONS)."""
    if max(options.impacts) > count:
        what = "candidate velocities left (the others dropped: see the notes)" if dropped else "candidate velocities"
        raise ValueError(f"impacts: {max(options.impacts)} impacts need as many distinct velocities; there are {count} "
                         f"{what}")
    total = sum(math.comb(count, n) for n in options.impacts) * sizes
    if total > MAX_EVALUATIONS:
        raise ValueError(f"impacts / velocity_count: {total} designs x samples to evaluate exceed {MAX_EVALUATIONS}; "
                         "fewer candidate velocities or impacts")


def design_experiment(case: CoatedPlateCase, prior: Prior, instruments=DEFAULT_INSTRUMENTS,
                      options: DesignOptions | None = None) -> ExperimentDesign:
    """The impacts to run to identify the film (2h1 and E1) of `case` (the known sphere, plate, nu1, rho1), whose
    film lies in `prior`, with `instruments` (Instrument objects): for each number of impacts in options.impacts
    the chosen Design (the module's docstring: Eqs. D1-D6), the single-impact and pair criteria, the notes.
    ValueError (naming the parameter) for bad input: a prior outside the forward model's valid range, an impact
    count larger than the candidate velocities, bad instruments or options."""
    if not isinstance(case, CoatedPlateCase):
        raise ValueError(f"case must be a CoatedPlateCase, got {type(case).__name__}")
    options = options or DesignOptions()
    instruments = check_instruments(instruments)
    fm = forward_model(options.model, options.film_model)
    ranges = fm.ranges()
    check_prior(case, prior, ranges, options.model)
    velocities, v_cr = candidate_velocities(case, prior, options)
    points = prior.points()
    _check_impacts(options, len(velocities), False, len(_subsets(len(instruments))) * len(points))
    forward = _Forward(case, fm.solver())
    rows, kept, notes = _rows(forward, points, velocities, ranges, options)
    _check_impacts(options, len(kept), len(kept) < len(velocities), 1)
    info, model = _information(rows, instruments)
    if options.model_error and options.film_model not in (None, "small/paraboloid"):
        notes.append(f"model error: measured for the small-strain law on the small-strain FEM; the law fitted in "
                     f"{options.film_model} was not validated there")
    ed = ExperimentDesign(case=case, prior=prior, instruments=instruments, options=options, model_text=fm.text,
                          critical_velocity=v_cr, candidates=kept, samples=points, designs={}, single_impact=None,
                          pair_criterion=None, notes=tuple(notes), solves=len(forward.cache), information=info,
                          model_information=model)
    return _search(ed)


def _search(ed: ExperimentDesign) -> ExperimentDesign:
    """The ExperimentDesign with its chosen designs (step 6), single-impact and pair criteria."""
    subsets = _subsets(len(ed.instruments))
    info_sub = np.stack([ed.information[:, :, list(s)].sum(axis=2) for s in subsets], axis=2)        # (S, K, M, 2, 2)
    sizes = np.array([len(s) for s in subsets])
    designs, notes = {}, list(ed.notes)
    for n in ed.options.impacts:
        chosen = _choose(info_sub, sizes, n)
        if chosen is None:
            notes.append(f"no design of {n} impacts tells 2h1 from E1 at every prior sample")
            continue
        designs[n] = _design(ed, chosen[0], subsets[chosen[1]])
    full = ed.information.sum(axis=2)                                                               # (S, K, 2, 2)
    single = log_sd(full)[..., 0].max(axis=0)
    pair = log_sd(full[:, :, None] + full[:, None, :])[..., 0].max(axis=0)
    np.fill_diagonal(pair, np.nan)
    finite = lambda a: np.where(np.isfinite(a), a, np.nan)                                  # noqa: E731
    return replace(ed, designs=designs, single_impact=finite(single), pair_criterion=finite(pair), notes=tuple(notes))


def measurements_for(velocity_values: dict, instruments) -> list[Measurement]:
    """The Measurement of each instrument's quantity at each impact: velocity_values {V0 [m/s]: {quantity: value}}
    (e.g. the forward model's values at a film, or the lab's measured ones), the sd from the instrument
    (Instrument.sd_at the value)."""
    instruments = check_instruments(instruments)
    out = []
    for v, values in velocity_values.items():
        for inst in instruments:
            if inst.quantity not in values:
                raise ValueError(f"velocity_values at V0 = {v!r} m/s lack the {inst.quantity} of its instrument")
            value = float(values[inst.quantity])
            out.append(Measurement(inst.quantity, value, inst.sd_at(value), float(v)))
    return out


__all__ = ["Instrument", "DEFAULT_INSTRUMENTS", "Prior", "DesignOptions", "Design", "ExperimentDesign",
           "DESIGN_TOLERANCE", "RECOMMEND_TOLERANCE", "design_experiment", "measurements_for", "log_sd"]
