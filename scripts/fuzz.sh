#!/usr/bin/env bash
# Runs every fuzz target of fuzz/ for a bounded time and reports what each
# found. Needs cargo-fuzz (`cargo install cargo-fuzz`); on a stable
# toolchain it runs with RUSTC_BOOTSTRAP=1, which lets cargo-fuzz use the
# sanitizer flags it needs.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cd fuzz && cargo fuzz list 2>/dev/null || ls fuzz_targets | sed 's/\.rs$//')
fi
command -v cargo-fuzz >/dev/null || { echo "cargo-fuzz is not installed: cargo install cargo-fuzz" >&2; exit 2; }
export RUSTC_BOOTSTRAP=1
status=0
for t in "${targets[@]}"; do
  mkdir -p "fuzz/corpus/$t"
  echo "== $t: ${seconds}s"
  if (cd fuzz && cargo fuzz run "$t" -- -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=10 2>&1 | tail -n 3); then
    echo "   no crash"
  else
    echo "   CRASH: see fuzz/artifacts/$t/"
    status=1
  fi
done
exit $status
