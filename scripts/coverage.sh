#!/usr/bin/env bash
# Line coverage of the Rust core and of the Python package by the whole suite (both test
# suites together: most of the core's export and binding paths are exercised from Python).
# Needs cargo-llvm-cov (`cargo install cargo-llvm-cov --version 0.6.16 --locked`, with
# `rustup component add llvm-tools-preview`) and coverage.py in .venv (`pip install coverage`).
# Writes target/coverage/{rust.txt,python.txt} and leaves the normal release build in .venv.
# Not part of `make test`: the instrumented build and run take about 15 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/coverage
mkdir -p "$out"
# shellcheck disable=SC1090
source <(cargo llvm-cov show-env --export-prefix)
cargo llvm-cov clean --workspace
cargo test --workspace --exclude g1cc-python --quiet
VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop --release --quiet  # release: the suite runs at its usual speed
.venv/bin/python -m coverage run --source=g1cc --omit='*/viewer_assets/*' -m pytest -q -p no:cacheprovider || true
.venv/bin/python -m coverage report --sort=cover > "$out/python.txt"
cargo llvm-cov report --summary-only --ignore-filename-regex '/tests/|examples/' > "$out/rust.txt"
cargo llvm-cov report --text --ignore-filename-regex '/tests/|examples/' > "$out/rust-lines.txt"
# Put the uninstrumented release build back.
env -u RUSTFLAGS -u CARGO_LLVM_COV -u LLVM_PROFILE_FILE -u CARGO_LLVM_COV_TARGET_DIR -u CARGO_TARGET_DIR \
  VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop --release --quiet
tail -n 3 "$out/rust.txt"
tail -n 3 "$out/python.txt"
