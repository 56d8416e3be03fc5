"""The shape of a job module: `add_arguments(parser)` adds its options, `run(args, parser)` runs it and returns the
exit code. `coatimpact <subcommand>` (coatimpact.cli) calls the two on its own parser; `job_main` calls them on a
parser of the module's own, for its tests (a job module's `main(argv)`)."""
from __future__ import annotations

import argparse


def job_main(module, argv) -> int:
    """Run a job module (add_arguments, run) on `argv` with a parser of its own (its description: the module's
    docstring); the exit code of its run."""
    ap = argparse.ArgumentParser(description=module.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    module.add_arguments(ap)
    return int(module.run(ap.parse_args(argv), ap) or 0)
