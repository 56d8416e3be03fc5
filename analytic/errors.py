"""The findings of the validity domain (`analytic.validity`): a prediction outside the range of the paper's model or
fit is a `ValidityWarning`; an impossible one (or, with strict=True, any finding) is a `ValidityError`.

Each names the quantity, its value, the valid range and where the range comes from. The gamma laws
(`analytic.contact`) warn with them; the checks of `analytic.validity` raise and collect them.
"""
from __future__ import annotations

import math


def number_text(x) -> str:
    """A value as printed in a finding: 4 significant digits, or 'inf'."""
    return "inf" if x == math.inf else f"{x:.4g}"


def range_text(valid_range) -> str:
    """'[lo, hi]' of a (lo, hi) tuple (a bound of +-inf prints as inf)."""
    lo, hi = valid_range
    return f"[{number_text(lo)}, {number_text(hi)}]"


class _Finding:
    """Fields shared by ValidityWarning and ValidityError."""

    def _init(self, quantity: str, value: float, valid_range: tuple, model: str | None = None,
              source: str = "", note: str = "", range_label: str | None = None):
        self.quantity = quantity
        self.value = float(value)
        self.valid_range = (float(valid_range[0]), float(valid_range[1]))
        self.model = model
        self.source = source
        self.note = note
        self.range_label = range_label or range_text(self.valid_range)

    @property
    def message(self) -> str:
        who = f"{self.model} model: " if self.model else ""
        text = f"{who}{self.quantity} = {number_text(self.value)} is outside the valid range {self.range_label}"
        if self.source:
            text += f" ({self.source})"
        if self.note:
            text += f"; {self.note}"
        return text

    def as_dict(self) -> dict:
        return dict(quantity=self.quantity, value=self.value, valid_range=self.valid_range, model=self.model,
                    source=self.source, note=self.note, message=self.message)

    def __str__(self):
        return self.message


class ValidityWarning(_Finding, UserWarning):
    """A prediction outside the range where the paper's model or fit was derived/calibrated.

    Fields: quantity, value, valid_range (lo, hi), model ('deep', 'shallow' or None for both),
    source (equation/section of the limit), note.
    """

    def __init__(self, quantity, value, valid_range, model=None, source="", note="", range_label=None):
        self._init(quantity, value, valid_range, model, source, note, range_label)
        UserWarning.__init__(self, self.message)


class ValidityError(_Finding, ValueError):
    """A prediction that is impossible (or, with strict=True, outside the validity domain).

    Same fields as ValidityWarning; `findings` lists every ValidityWarning of the prediction
    when it was raised by strict=True.
    """

    def __init__(self, quantity, value, valid_range, model=None, source="", note="", range_label=None,
                 findings=()):
        self._init(quantity, value, valid_range, model, source, note, range_label)
        self.findings = list(findings)
        msg = self.message
        if len(self.findings) > 1:
            msg += f" (and {len(self.findings) - 1} more finding(s): " \
                   + "; ".join(f.quantity for f in self.findings[1:]) + ")"
        ValueError.__init__(self, msg)

    def __str__(self):
        return self.args[0]

    @classmethod
    def from_warning(cls, w: ValidityWarning, findings=()) -> "ValidityError":
        return cls(w.quantity, w.value, w.valid_range, w.model, w.source, w.note, w.range_label, findings)
