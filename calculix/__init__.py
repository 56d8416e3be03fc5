"""CalculiX/Abaqus interop: our models as input decks (`.inp`), ccx run on them, its results read back in SI.

Layout, from the bottom: `options` (how a deck is written, what it models, a written deck), `mesh` (the coated
plate's Gmsh mesh as arrays, the rigid sphere's band, the axis probes), `sphere_mesh` (the elastic sphere's CAX4
mesh), `parse` (a deck, ccx's .dat and .sta read back), `blocks` (the deck text both writers share), `deck` (the
static and impact decks with a rigid sphere, `coatimpact export`), `sphere_deck` (the impact with an elastic
sphere, the impact cross-check's), `errors` (CcxError), `run` (ccx as a subprocess), `results` (a run's F(delta)
and impact histories in SI). The package imports only `coatimpact.analytic` and `coatimpact.meshing` (no dolfinx:
the decks take the dolfinx run's settings as they are and size them by `coatimpact.meshing.sizing`); the
comparisons with dolfinx are coatimpact.verification.crosscheck_calculix's.
"""
