"""Figures, reports and claim checks comparing the paper's theory with our solutions and FEM."""
