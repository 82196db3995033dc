#!/usr/bin/env bash
# Coverage-guided fuzzing of the layout reader and the mesh loaders with libFuzzer, for a bounded
# time per target: `bash fuzz/run.sh [SECONDS]` (default 60). Builds on the stable toolchain: the
# coverage instrumentation is stable codegen options (no sanitizer; Rust is memory-safe, the hunt
# is for panics, hangs and bad round trips). New inputs go to a temporary corpus; the committed
# seeds in fuzz/corpus/TARGET stay as they are. Exits non-zero if a target finds a failure.
set -euo pipefail
cd "$(dirname "$0")"
seconds="${1:-60}"
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
  -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
  -Cllvm-args=-sanitizer-coverage-trace-compares -Cdebug-assertions"
# An explicit target keeps the instrumentation off build scripts and proc macros (host code).
triple="$(rustc -vV | sed -n 's/^host: //p')"
cargo build --release --bins --quiet --target "$triple"
work="$(mktemp -d)"
# layout_resealed reseals each input's header and checksum before reading, so it starts from the
# layout seeds and reaches what lies behind the CRC-32 check.
for target in layout layout_resealed mesh_obj mesh_gltf mesh_stl lenses; do
  mkdir -p "$work/$target"
  log="$work/$target.log"
  seeds="corpus/${target%_resealed}"
  if ! ./target/"$triple"/release/"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$work/$target-" "$work/$target" "$seeds" >"$log" 2>&1; then
    tail -40 "$log"
    echo "fuzz: $target FAILED; the input is in $work/$target-*" >&2
    exit 1
  fi
  # libFuzzer ends with "Done N runs in S second(s)"; its last status line has the coverage.
  runs="$(grep -E '^Done [0-9]+ runs' "$log" | tail -1 || true)"
  cov="$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9]+[a-zA-Z]*' "$log" | tail -1 || true)"
  echo "fuzz: $target: ${runs:-no summary} (${cov:-no coverage line})"
done
