"""Runs: the bottom layer of every FEM job.

The run store (`store`: one checksummed HDF5 record per run, a run's `to_record()` of coatimpact.fem.results), the
resumable sweeps over it (`sweep`; their outcome `outcome`, whose `run(point)` is the stored run as its solver's type;
the backends, the local process pool or this process `pool` and the MPI ranks `mpi_sweep`, and their process
plumbing `processes`), the provenance every record carries and the solver
sources' hash that keys a run (`provenance`), the progress bars of long runs (`progress`), the observed order of
a resolution study (`convergence`), the jobs' text and table helpers (`text`) and the shape of a job module
(`job`: add_arguments and run, what `coatimpact <subcommand>` calls).
It imports the analytic model, meshing and fem only: nothing from calibration or verification.
"""
