# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= results/demo

.PHONY: demo test bench mpi test-mpi dist wheel-demo docs serve-docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[test]"
	touch $@ $(VENV)/.installed

$(VENV)/.installed-docs: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[docs]"
	touch $@ $(VENV)/.installed

# `--solver petsc` (distributed solves): MPICH and OpenBLAS from the system packages where missing,
# then PETSc built from source by pip, and petsc4py against it without an isolated build (which
# would compile PETSc a second time); mpi4py from source too, its binary wheel looking for another
# MPICH library name than Debian's. Cold: about 23 minutes on 2 cores; from pip's wheel cache, 12 s.
PETSC_CONFIGURE_OPTIONS ?= --with-fc=0 --with-debugging=0 --with-cuda=0
PETSC_VERSION ?= 3.26
$(VENV)/.installed-mpi: | $(VENV)/.installed
	if command -v apt-get >/dev/null 2>&1 && ! (command -v mpicc >/dev/null 2>&1 && ldconfig -p | grep -q libopenblas); then \
	  apt-get update -qq && apt-get install -y -qq mpich libmpich-dev libopenblas-dev >/dev/null; fi
	$(BIN)/python -m pip install -q "cython>=3" "setuptools>=70" wheel numpy
	MPICC=mpicc $(BIN)/python -m pip install -q --no-binary=mpi4py mpi4py  # against the system's MPICH
	PETSC_CONFIGURE_OPTIONS="$(PETSC_CONFIGURE_OPTIONS)" MPICC=mpicc $(BIN)/python -m pip install -q "petsc==$(PETSC_VERSION).*"
	PETSC_CONFIGURE_OPTIONS="$(PETSC_CONFIGURE_OPTIONS)" MPICC=mpicc \
	  $(BIN)/python -m pip install -q --no-build-isolation "petsc4py==$(PETSC_VERSION).*"
	touch $@

mpi: $(VENV)/.installed-mpi

# the distributed solver's tests, which then fail rather than skip
test-mpi: $(VENV)/.installed-test $(VENV)/.installed-mpi
	PCSLAB_REQUIRE_MPI=1 $(BIN)/python -m pytest -q tests/test_petsc.py

demo: $(VENV)/.installed
	$(BIN)/pcslab demo --out $(OUT)

test: $(VENV)/.installed-test
	$(BIN)/python -m pytest -q

# ruff's lint and format checks, configured in pyproject.toml ([tool.ruff])
lint: $(VENV)/.installed-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

bench: $(VENV)/.installed
	$(BIN)/python -m pip install -q -e ".[bench]"
	for b in linear_solve compression cells cells_nonlinear sweep optimize crush kill_resume friction amg_tuning scale harley_discs voronoi irregularity harley_laguerre imports; do $(BIN)/python benchmarks/$$b.py | tail -1; done

# the wheel and sdist, checked as an index would check them
dist: $(VENV)/.installed
	$(BIN)/python -m pip install -q -e ".[dist]"
	rm -rf dist
	$(BIN)/python -m build -q --outdir dist . >/dev/null
	$(BIN)/twine check --strict dist/*

# the wheel installed in a fresh virtual environment, and the main job run from it, outside the tree
WHEEL_VENV ?= $(abspath build/wheel-venv)
wheel-demo: dist
	rm -rf $(WHEEL_VENV)
	$(PYTHON) -m venv $(WHEEL_VENV)
	$(WHEEL_VENV)/bin/python -m pip install -q dist/*.whl
	cd $(dir $(WHEEL_VENV)) && $(WHEEL_VENV)/bin/pcslab demo --out $(abspath build/wheel-demo) >/dev/null
	test -s build/wheel-demo/summary.json && echo "wheel-demo: $$($(WHEEL_VENV)/bin/pcslab --version) ran the demo from its wheel"

# the documentation site (mkdocs.yml) in site/, strict: a broken link, a missing page or a
# docstring that cannot be read fails the build. Never --quiet: it hides the warnings from
# --strict too. Material's banner about MkDocs 2 is silenced.
DOCS_PORT ?= 8000
docs: $(VENV)/.installed-docs
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site
	@echo "docs: the site is in site/ (open site/index.html, or make serve-docs)"

# the same site, rebuilt as its sources change, on this machine only
serve-docs: $(VENV)/.installed-docs
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs serve --strict --dev-addr 127.0.0.1:$(DOCS_PORT)

clean:
	rm -rf $(VENV) results build dist site .cache
