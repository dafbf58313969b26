#!/usr/bin/env bash
# Coverage-guided fuzzing (cargo-fuzz, libFuzzer) of the three readers and of the whole
# pipeline, FUZZ_SECONDS seconds a target (default 60). Seeds: the meshes of tests/data and,
# when present, of ../shared/meshes (files under 64 KiB; under 8 KiB for the pipeline). The
# readers run under AddressSanitizer (the twin search and the vector kernels hold unsafe code);
# the pipeline without it, where it would cost 100x the executions. Needs a nightly toolchain and
# cargo-fuzz (`cargo install cargo-fuzz`). Findings go to fuzz/artifacts/<target>/; the
# executions, coverage and findings of each target are printed at the end of its run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
shared=${SHARED_MESHES:-../shared/meshes}
seed() {  # target, largest size, extension...
    local target=$1 size=$2; shift 2
    mkdir -p "fuzz/corpus/$target"
    for extension in "$@"; do
        find tests/data "$shared" -type f -name "*.$extension" -size "-$size" 2>/dev/null \
            | while read -r file; do cp -n "$file" "fuzz/corpus/$target/$(echo "$file" | tr '/' '_')"; done
    done
}
seed read_obj 64k obj
seed read_off 64k off
seed read_ply 64k ply
seed build_and_save 8k obj
for target in read_obj read_off read_ply build_and_save; do
    sanitizer=address
    [ "$target" = build_and_save ] && sanitizer=none
    echo "== $target, ${seconds} s, sanitizer $sanitizer"
    mkdir -p "fuzz/artifacts/$target"
    (cd fuzz && cargo +nightly fuzz run -O -s "$sanitizer" "$target" "corpus/$target" -- \
        -max_total_time="$seconds" -timeout=30 -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 2>&1) \
        | grep -E "^(#[0-9]+ *DONE|stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added|stat::peak_rss_mb|==[0-9]+==|SUMMARY|artifact_prefix|Test unit written)" || true
done
ls -1 fuzz/artifacts/*/ 2>/dev/null | grep -v '^$' || true
