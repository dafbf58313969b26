# Two commands set everything up on a fresh machine: `make demo` and `make test`.
# Both create .venv when missing, build the Rust extension into it and install what is needed;
# both are quick when nothing changed (the build stamp depends on every Rust and build file).

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.g1cc-built
REQUIREMENTS_STAMP := $(VENV)/.requirements
RUST_SOURCES := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml pyproject.toml
# cadquery-ocp-novtk (OpenCascade), pygismo (G+Smo), trimesh, meshio, vtk and rhino3dm are readers for the
# export tests, never g1cc dependencies; dask and pyarrow the batch extra; nbclient, nbformat and
# ipykernel run the example notebooks.
PY_REQUIREMENTS := 'maturin>=1.7,<2' 'numpy>=1.24' 'scipy>=1.10' 'tqdm>=4.60' 'matplotlib>=3.7' 'pyvista>=0.43' 'pytest>=7' 'hypothesis>=6' 'cadquery-ocp-novtk>=7.7' 'pygismo>=25' 'trimesh>=4' 'rhino3dm>=8' 'meshio>=5' 'vtk>=9.2' 'dask[distributed]>=2024.1' 'pyarrow>=14' 'nbclient>=0.8' 'nbformat>=5' 'ipykernel>=6' 'mypy>=1.5' 'sphinx>=7' 'myst-parser>=2'

SYSTEM_STAMP := $(VENV)/.system-packages

.PHONY: demo test test-rust test-python bench bench-quick fuzz wheel docs clean

# Offscreen renders need Mesa's EGL: pick it when there is no display.
export VTK_DEFAULT_OPENGL_WINDOW ?= vtkEGLRenderWindow

$(SYSTEM_STAMP): scripts/install-system-packages.sh
	bash scripts/install-system-packages.sh
	mkdir -p $(VENV) && touch $@

$(REQUIREMENTS_STAMP): Makefile
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check $(PY_REQUIREMENTS)
	touch $@

$(STAMP): $(SYSTEM_STAMP) $(REQUIREMENTS_STAMP) $(RUST_SOURCES)
	VIRTUAL_ENV=$(abspath $(VENV)) $(BIN)/maturin develop --release --quiet
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/g1cc demo

test: test-rust test-python

test-rust:
	cargo test --workspace --exclude g1cc-python --quiet

test-python: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/bench_mesh.py
	$(BIN)/python bench/bench_surface.py
	$(BIN)/python bench/bench_analysis.py
	$(BIN)/python bench/bench_export.py
	$(BIN)/python bench/bench_vs_opensubdiv.py

# Before a change to a hot path: the OpenSubdiv ratios on three meshes, under a minute.
bench-quick: $(STAMP)
	$(BIN)/python bench/bench_vs_opensubdiv.py --quick

# Coverage-guided fuzzing of the readers and the pipeline, FUZZ_SECONDS a target (nightly Rust
# and cargo-fuzz; docs/reliability.md). Not part of `make test`.
fuzz:
	bash scripts/fuzz.sh

# The documentation site (the API from the docstrings, the pages of docs/) into docs/site/_build.
docs: $(STAMP)
	$(BIN)/python -m sphinx -q -W -b html docs/site docs/site/_build
	@echo "open docs/site/_build/index.html"

# The abi3 wheel (CPython 3.11 and later) and the source distribution, into dist/.
wheel: $(STAMP)
	$(BIN)/maturin build --release --quiet --out dist
	$(BIN)/maturin sdist --out dist

clean:
	rm -rf $(VENV) target dist docs/site/_build
