#!/usr/bin/env bash
# Builds tests/fuzz/fuzz_chain with clang++ -fsanitize=fuzzer,address,undefined and runs it
# for a bounded time on a seed corpus it creates. Exits non-zero on a crash, a sanitizer
# report, a timeout or an out-of-memory (libFuzzer's exit code), or a build failure.
#
#   tests/fuzz/run.sh [seconds]          (default 60; env FUZZ_BUILD_DIR, FUZZ_JOBS, CXX)
#
# Needs clang and its libFuzzer runtime (Debian: apt-get install clang libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/../.."

seconds="${1:-${FUZZ_SECONDS:-60}}"
build="${FUZZ_BUILD_DIR:-build/fuzz}"
cxx="${CXX:-clang++}"
lock="${FUZZ_LOCK:-/tmp/screwjet-build.lock}"

command -v "$cxx" >/dev/null || { echo "run.sh: $cxx not found (apt-get install clang)" >&2; exit 2; }

maybe_lock() { if command -v flock >/dev/null; then flock "$lock" "$@"; else "$@"; fi; }

maybe_lock cmake -S . -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Debug \
  -DSCREWJET_BUILD_FUZZERS=ON -DSCREWJET_BUILD_TESTS=OFF -DSCREWJET_BUILD_PYTHON=OFF \
  -DSCREWJET_INSTALL=OFF >/dev/null
maybe_lock cmake --build "$build" --target fuzz_chain -j"${FUZZ_JOBS:-2}"

corpus="$build/corpus"
artifacts="$build/artifacts"
mkdir -p "$corpus" "$artifacts"
# Seed corpus: deterministic byte patterns (all zeros, all ones, ramps, a pseudo-random
# stream from a fixed LCG), so every run starts from the same inputs.
python3 - "$corpus" <<'PY'
import os, sys
out = sys.argv[1]
seeds = {
    "zeros": bytes(256),
    "ones": b"\xff" * 256,
    "ramp": bytes(range(256)),
    "ramp_down": bytes(range(255, -1, -1)),
    "small": bytes([0, 1, 2, 3, 4, 5, 6, 7]),
}
x = 20140301
for s in range(12):
    buf = bytearray()
    for _ in range(64 + 48 * s):
        x = (1103515245 * x + 12345) % (1 << 31)
        buf.append((x >> 16) & 0xFF)
    seeds[f"lcg{s:02d}"] = bytes(buf)
for name, data in seeds.items():
    with open(os.path.join(out, "seed_" + name), "wb") as f:
        f.write(data)
PY

export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
echo "== fuzz_chain for ${seconds}s (corpus $corpus, crashes in $artifacts)"
"$build/tests/fuzz/fuzz_chain" "$corpus" -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 -artifact_prefix="$artifacts/"
