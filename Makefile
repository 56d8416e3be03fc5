# coatimpact: every target sets up its own venv from a clean clone.
SHELL := /bin/bash
VENV  := .venv
PY    := $(VENV)/bin/python
CLI   := $(VENV)/bin/coatimpact
STAMP := $(VENV)/.stamp-installed
export OMP_NUM_THREADS := 1
export OPENBLAS_NUM_THREADS := 1
export MPLBACKEND := Agg

# A Python >= 3.12 interpreter: the first candidate that really runs (pyenv shims may not).
PYTHON ?= $(shell for p in python3.13 python3.12 python3 /root/.pyenv/versions/3.1[2-9]*/bin/python3; do \
  if $$p -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' >/dev/null 2>&1; then echo $$p; break; fi; done)

QUICK ?= 0

.PHONY: help venv lock test test-full figures-analytic calibrate-gamma verify-fig4 lambda-sweep reproduce unified plate-kernel crosscheck-calculix findings readme-findings bench clean

help:
	@echo "make test              analytic suite + coarse FEM checks (what CI runs), in a random order (seed printed)"
	@echo "make lock              re-resolve the dependencies and rewrite requirements.lock (the venv installs from it)"
	@echo "make test-full         full-resolution FEM verification checks"
	@echo "make figures-analytic  analytic figures, data and claim tables -> results/analytic/"
	@echo "make calibrate-gamma   static FEM sweep, gamma refit, Fig. 2 / A3, report (QUICK=1: coarse; PROMOTE=1: commit the new coefficients to analytic/data)"
	@echo "make verify-fig4       Fig. 4 cases: HAM, ODE, FEM, report (QUICK=1: coarse; KINEMATICS=neo-hookean or abaqus-nlgeom GAP=sphere: finite strain)"
	@echo "make lambda-sweep      the lambda sweep's FEM points (Figs. 7, 10, A6, A7) alone (KINEMATICS=abaqus-nlgeom GAP=sphere: that film model; QUICK=1)"
	@echo "make reproduce         every job + the paper's studies -> results/index.md, index.html (QUICK=1: quick presets)"
	@echo "make plate-kernel      the plate's step response by FEM, the unified model's table -> results/plate_kernel/ (PROMOTE=1: the package data)"
	@echo "make unified           one contact law (static FEM fit) and the unified impact model vs the Fig. 12 FEM -> results/unified/ (QUICK=1: coarse)"
	@echo "make crosscheck-calculix static F(delta) in CalculiX vs dolfinx (same mesh), Hertz check -> results/crosscheck_calculix (installs calculix-ccx if missing)"
	@echo "                       IMPACT=1: also the impact (Fig. 12 case, V0 = 0.1, 0.86, 8.6 m/s, elastic sphere in ccx; tens of minutes, not run by CI)"
	@echo "                       VALIDATION=1: also the impact at the validation set's corner points (not run by CI)"
	@echo "make findings          rewrite docs/findings.md's 'What we found' from results/*/findings.json (ONLY='analytic fig4': just those blocks)"
	@echo "                       and docs/jobs.md's timings from results/bench/jobs.json (make readme-findings: the same target)"
	@echo "make bench             speed tables (bench/)"

venv: $(STAMP)

# The venv installs exactly the locked set (requirements.lock: every package, transitive ones, pip and setuptools
# included), so a clone next year gets today's versions; `make lock` regenerates it, tests/test_install.py checks
# the venv against it.
LOCK := requirements.lock

$(STAMP): pyproject.toml $(LOCK)
	@test -n "$(PYTHON)" || { echo "error: no Python >= 3.12 found; set PYTHON=/path/to/python3.12"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -c $(LOCK) pip setuptools
	$(PY) -m pip install --quiet -c $(LOCK) --no-build-isolation -e '.[fem,test]'
	touch $@

# Resolve pyproject.toml's dependencies afresh in a scratch venv and write every installed version to the lock.
lock:
	@test -n "$(PYTHON)" || { echo "error: no Python >= 3.12 found; set PYTHON=/path/to/python3.12"; exit 1; }
	rm -rf .lock-venv
	$(PYTHON) -m venv .lock-venv
	.lock-venv/bin/python -m pip install --quiet --upgrade pip setuptools
	.lock-venv/bin/python -m pip install --quiet '.[fem,test]'
	{ echo "# Every package of the project venv, pinned (make lock; Python $$(.lock-venv/bin/python -c 'import platform; print(platform.python_version())'), $$(date -u +%F))."; \
	  .lock-venv/bin/python -m pip freeze --all --exclude-editable | grep -v -i '^coatimpact' | LC_ALL=C sort -f; } > $(LOCK)
	rm -rf .lock-venv build
	@echo "wrote $(LOCK) ($$(grep -vc '^#' $(LOCK)) packages)"

# PYTEST_ARGS: e.g. "-p randomly --randomly-seed=N" (replay an order) or "-p no:randomly --reverse".
# TEST_WORKERS: processes the test files are shared among (pytest-xdist; a file's tests stay in one process, so a
# module's fixture runs once); 0 runs them in this process.
PYTEST_ARGS ?=
TEST_WORKERS ?= 2
test: $(STAMP)
	$(PY) -m pytest -q --durations=10 -n $(TEST_WORKERS) --dist loadfile $(PYTEST_ARGS)

test-full: $(STAMP)
	@$(CHROMIUM_INSTALL)
	$(PY) -m pytest -q -m full

figures-analytic: $(STAMP)
	$(CLI) figures-analytic --out results/analytic

calibrate-gamma: $(STAMP)
	$(CLI) calibrate --out results/calibration $(if $(filter 1,$(QUICK)),--quick,) $(if $(filter 1,$(PROMOTE)),--promote,)

KINEMATICS ?= small
GAP ?= paraboloid
# the output folder: results/fig4[-quick][-<kinematics>-<gap>][-side-by-side], the film model named unless small
# strain with the paraboloid gap (verification.folders.fig4_out: `coatimpact verify-fig4` names it, no --out here)
verify-fig4: $(STAMP)
	$(CLI) verify-fig4 --kinematics $(KINEMATICS) --gap $(GAP) $(if $(filter 1,$(QUICK)),--quick,) $(if $(filter 1,$(SIDE_BY_SIDE)),--side-by-side,)

REPRODUCE_WORKERS ?= 2
# reuses verify-fig4's runs of the same film model and preset from results/fig4[-quick][-<kinematics>-<gap>]
lambda-sweep: $(STAMP)
	$(CLI) study lambda_sweep --kinematics $(KINEMATICS) --gap $(GAP) --workers $(REPRODUCE_WORKERS) $(if $(filter 1,$(QUICK)),--quick,)

reproduce: $(STAMP)
	@$(CHROMIUM_INSTALL)
	$(CLI) reproduce --results results --workers $(REPRODUCE_WORKERS) $(if $(filter 1,$(QUICK)),--quick,)

unified: $(STAMP)
	$(CLI) unified --out results/unified $(if $(filter 1,$(QUICK)),--quick,)

plate-kernel: $(STAMP)
	$(CLI) plate-kernel $(if $(filter 1,$(QUICK)),--quick --out results/plate_kernel-quick,--out results/plate_kernel) $(if $(filter 1,$(PROMOTE)),--promote,)

crosscheck-calculix: $(STAMP)
	@command -v ccx >/dev/null 2>&1 || { apt-get update && apt-get install -y calculix-ccx; }
	$(CLI) crosscheck-calculix --out results/crosscheck_calculix$(if $(filter 1,$(QUICK)),-quick --quick,) $(if $(filter 1,$(IMPACT)),--impact,) $(if $(filter 1,$(VALIDATION)),--validation,) $(if $(filter 1,$(PROMOTE)),--promote,)

# the generated blocks of the manual (docs/); readme-findings is its old name, kept so that old instructions work
findings readme-findings: $(STAMP)
	$(CLI) findings --results results --page docs/findings.md $(if $(ONLY),--only $(ONLY),)
	$(PY) bench/bench_jobs.py --page docs/jobs.md

bench: $(STAMP)
	$(PY) bench/bench_analytic.py
	$(PY) bench/bench_static.py
	$(PY) bench/bench_dynamic.py
	$(PY) bench/bench_cluster.py
	$(PY) bench/bench_distributed.py
	$(PY) bench/bench_jobs.py
	$(PY) bench/bench_test_suite.py

clean:
	rm -rf $(VENV) .lock-venv results/analytic results/fig4* results/index.* results/table1.md results/logs results/fig6* results/fig8a* \
	  results/lambda_sweep* results/fig11* results/fig12* results/conclusion2* results/fig13* results/crosscheck_calculix* results/plate_kernel* results/identify* build *.egg-info

# Chromium, installed when missing (as crosscheck-calculix installs ccx): `make reproduce` renders a screenshot of the
# page's top with it (results/index.png), `make test-full` loads the page in it (tests/test_page_browser.py; with
# COATIMPACT_RESULTS=results that folder's page, else a QUICK reproduction of its own). Without it the screenshot is
# left out and the browser test skips.
CHROMIUM_INSTALL = command -v chromium >/dev/null 2>&1 || { apt-get update && apt-get install -y chromium; } || \
  echo "chromium could not be installed: no screenshot of the page, the browser test skips"
