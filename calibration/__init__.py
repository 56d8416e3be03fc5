"""gamma1/gamma2 recalibration from the static FEM (Appendix A2)."""
