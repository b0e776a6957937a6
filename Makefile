# covder: build, test and figure targets.
# A fresh clone needs only python3 (>= 3.11): every target creates .venv on first use.

VENV   := .venv
PY     := $(VENV)/bin/python
PYTHON ?= python3
PIP    := $(PY) -m pip --disable-pip-version-check
SNAKEMAKE := $(VENV)/bin/snakemake
SENTINEL  := $(VENV)/.installed

# Rules in the workflow call `python`; make it the venv's.
export PATH := $(abspath $(VENV))/bin:$(PATH)

.DEFAULT_GOAL := test

.PHONY: install paper smoke scans test test-all package-test bench lint report docs cluster-test lock clean mutation

install: $(SENTINEL)

$(SENTINEL): pyproject.toml constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q -c constraints.txt -e '.[paper,dev,cluster,docs]'
	touch $@

paper: $(SENTINEL)
	$(SNAKEMAKE) --cores all

smoke: $(SENTINEL)
	$(SNAKEMAKE) --cores all --configfile config/smoke.yaml

# Your own meshes (config `scans`, docs/scans.rst) through the paper's figures, into
# results/scans/{name}/; e.g. make scans SCANS=config/scan_example.yaml
SCANS ?= config/scan_example.yaml
scans: $(SENTINEL)
	$(SNAKEMAKE) scans --cores all --configfile $(SCANS)
	$(SNAKEMAKE) scans --configfile $(SCANS) --report results/scans/report.html

# The default suite (pytest's addopts: -m "not slow"); the smoke workflow it runs end to
# end starts in the background at the first test (tests/conftest.py).
test: $(SENTINEL)
	$(PY) -m pytest

# Also the slow tests: convergence sweeps, the whole smoke workflow killed and resumed.
test-all: $(SENTINEL)
	$(PY) -m pytest -m ""

# python -m build (sdist + wheel), twine check, the wheel alone in a fresh venv (no
# extras) running covder check and an example (tests/test_packaging.py; CI runs it).
package-test: $(SENTINEL)
	$(PY) -m pytest -m packaging tests/test_packaging.py

bench: $(SENTINEL)
	$(VENV)/bin/covder bench

# Mutation testing (issue 23; not in CI): every module of core, reduced and apps mutated by
# cosmic-ray and run against the tests of ITS OWN test files (tests/mutation/modules.toml)
# that execute the mutated line (coverage per test); report in
# results/mutation/report.{csv,md}, reasons for survivors in tests/mutation/annotations.csv.
# Resumes where a run stopped. One layer or module: make mutation LAYER=core,
# make mutation MODULE=core/dec.py; JOBS=2 runs two test processes at a time;
# MAX=N runs at most N mutants per module (a pilot); SAMPLE=0.05 (a fraction of every
# module) or SAMPLE=300 (per layer, shared by module size) a seeded random sample (SEED=0);
# FULL=1 runs every mutant against all of its module's own tests (the slow way, to check
# the selection).
mutation: $(SENTINEL)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 $(PY) -m covder.tools.mutation \
	  run $(if $(LAYER),--layer "$(LAYER)") $(if $(MODULE),--module "$(MODULE)") \
	  --jobs $(or $(JOBS),1) $(if $(MAX),--max-mutants $(MAX)) $(if $(FULL),--full) \
	  $(if $(SAMPLE),--sample $(SAMPLE) --seed $(or $(SEED),0))

# ruff, then the import contracts of pyproject.toml's [tool.importlinter] (the layers;
# uncached: a full analysis takes a second and leaves no cache folder behind)
lint: $(SENTINEL)
	$(VENV)/bin/ruff check src tests workflow/scripts examples docs
	$(VENV)/bin/lint-imports --no-cache

# Builds what is missing first (a no-op after make paper), then the self-contained report.
report: $(SENTINEL)
	$(SNAKEMAKE) --cores all
	$(SNAKEMAKE) --report results/report.html

# The documentation site into docs/_build/html (Sphinx, warnings are errors): the pages
# rendered from results/ (COVDER_RESULTS=DIR reads another results folder; missing
# tables give notes naming their make target), the API reference, the gallery of
# examples/ (run as scripts).
DOCS_RESULTS ?= results
docs: $(SENTINEL)
	COVDER_RESULTS=$(abspath $(DOCS_RESULTS)) $(PY) -m sphinx -W --keep-going -q -b html docs docs/_build/html

# A real one-node SLURM (apt-get slurm-wlm munge; needs root): a subset of the smoke
# workflow (Figure 3's chain and Figure 6's tables, 14 jobs) through profiles/slurm and
# locally, each job's CPUs / memory / time limit checked, tables compared; the daemons are
# stopped afterwards. COVDER_CLUSTER_TARGETS=all runs the whole smoke workflow.
cluster-test: $(SENTINEL)
	bash tests/cluster/local-slurm.sh run

lock: $(SENTINEL)
	{ \
	  echo "# Exact pins for every package in the project environment (the project itself excluded)."; \
	  echo "# Used as: python -m pip install -c constraints.txt -e '.[paper,dev,cluster]'  (see the Makefile)."; \
	  echo "# Regenerate from the current .venv with:  make lock"; \
	  $(PIP) freeze --exclude-editable --exclude covder; \
	} > constraints.txt.tmp
	mv constraints.txt.tmp constraints.txt
	touch $(SENTINEL)

# Removes workflow state and generated results (keeps results/README.md); never touches .venv.
clean:
	rm -rf .snakemake .pytest_cache .ruff_cache docs/_build docs/_generated docs/api/generated docs/gallery
	if [ -d results ]; then \
	  find results -mindepth 1 -maxdepth 1 ! -name README.md -exec rm -rf {} +; \
	fi
