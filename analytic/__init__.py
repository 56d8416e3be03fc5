"""Closed-form and ODE theory of the paper (pure numpy/scipy; imports nothing from fem/).

Pan, Peng, Liu, Wei, "Impact model of sphere on the coated plate", IJSS 2023.
Symbols follow the paper: h1 and h2 are HALF thicknesses (film 2h1, plate 2h2).
"""
from .case import CoatedPlateCase, table_a1_case  # noqa: F401
