#!/usr/bin/env bash
# Line coverage of the Rust crates and of the Python package by the whole suite, both test
# suites together (most of the core's export and binding paths are reached from Python):
# LLVM source-based coverage (rustc -C instrument-coverage, llvm-profdata and llvm-cov from
# `rustup component add llvm-tools-preview`) and coverage.py (`pip install coverage` in .venv).
# The instrumented build lives in target/coverage/build, so the normal build is untouched; the
# release extension is put back into .venv at the end. Writes target/coverage/{rust.txt,
# rust-files.txt,python.txt}. Not part of `make test`: about 15 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out="$PWD/target/coverage"
rm -rf "$out/profiles"
mkdir -p "$out/profiles"
tools="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
[ -x "$tools/llvm-cov" ] || { echo "llvm-tools missing: rustup component add llvm-tools-preview" >&2; exit 1; }

instrumented() {
  RUSTFLAGS="-C instrument-coverage" CARGO_TARGET_DIR="$out/build" LLVM_PROFILE_FILE="$out/profiles/%p-%m.profraw" "$@"
}
# Release builds: the Python suite runs at its usual speed (a debug core would take hours).
instrumented cargo test --release --workspace --exclude g1cc-python --quiet
binaries=$(instrumented cargo test --release --workspace --exclude g1cc-python --no-run --message-format=json 2>/dev/null |
  sed -n 's/.*"executable":"\([^"]*\)".*/\1/p')
instrumented env VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop --release --quiet
# coverage.py in every Python process the tests start too (the CLI and viewer subprocesses),
# through a .pth file present only during the run.
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
printf 'import coverage; coverage.process_startup()\n' > "$site/g1cc-coverage-run.pth"
trap 'rm -f "$site/g1cc-coverage-run.pth"' EXIT
printf '[run]\nsource = g1cc\nparallel = true\ndata_file = %s/.coverage\n' "$out" > "$out/coveragerc"
rm -f "$out"/.coverage*
# The Ctrl-C latency test measures time and fails on the slower instrumented build: not a gap.
COVERAGE_PROCESS_START="$out/coveragerc" instrumented .venv/bin/python -m pytest -q -p no:cacheprovider \
  --deselect tests/test_reliability.py::test_ctrl_c_interrupts_a_long_evaluation_promptly
rm -f "$site/g1cc-coverage-run.pth"
.venv/bin/python -m coverage combine --rcfile="$out/coveragerc" --quiet
.venv/bin/python -m coverage report --rcfile="$out/coveragerc" -m --sort=cover > "$out/python.txt"

"$tools/llvm-profdata" merge -sparse "$out"/profiles/*.profraw -o "$out/merged.profdata"
objects=()
for binary in $binaries; do objects+=(--object "$binary"); done
extension=$(ls "$out"/build/release/lib_core.so)
ignore='(/tests/|/examples/|/\.cargo/registry/|/rustc/|/\.rustup/)'
"$tools/llvm-cov" report --instr-profile="$out/merged.profdata" "$extension" "${objects[@]}" \
  --ignore-filename-regex="$ignore" > "$out/rust.txt"
"$tools/llvm-cov" show --instr-profile="$out/merged.profdata" "$extension" "${objects[@]}" \
  --ignore-filename-regex="$ignore" --show-line-counts-or-regions > "$out/rust-lines.txt"

# The uninstrumented release extension back into .venv (its build in target/ is current).
VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop --release --quiet
tail -n 1 "$out/rust.txt"
tail -n 1 "$out/python.txt"
