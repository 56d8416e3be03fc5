"""`python -m coatimpact <subcommand>`: the same command line as the `coatimpact` script (coatimpact.cli), for a
launcher that starts a module, e.g. `mpiexec -n N python -m mpi4py.futures -m coatimpact calibrate ...`."""
import sys

from coatimpact.cli import main

sys.exit(main())
