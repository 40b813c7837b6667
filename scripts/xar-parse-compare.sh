#!/usr/bin/env bash
# Times stsc's `.xar` reader against a Python `xml.etree` reader of the same
# file, side by side, and `stsc inspect` of the file as a whole process
# against `xml.etree`'s parse alone (docs/performance.md, "Reading a 5 MB
# .xar").
#
#   scripts/xar-parse-compare.sh [PYTHON_RUNS]
#
# The criterion benchmark `read/xar-5MB` generates the file and leaves it in
# target/bench-data/bench.xar; the Python reader (scripts/xar_etree_reader.py)
# then parses that very file, walks every curve, key and tangent and turns
# them into numbers, which is the work stsc's reader does.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-20}"
target="${CARGO_TARGET_DIR:-target}"
mkdir -p target
cargo build --release --quiet --bin stsc
cargo bench --bench pipeline -- 'read/xar-5MB' --warm-up-time 2 --measurement-time 10 >target/xar-compare-bench.log 2>&1 ||
  { cat target/xar-compare-bench.log >&2; exit 1; }
python3 scripts/xar_etree_reader.py target/bench-data/bench.xar "$runs" >target/xar-compare-python.json
STSC="$target/release/stsc" RUNS="$runs" TARGET="$target" python3 - <<'PY'
import json, os, statistics, subprocess, time
size = os.path.getsize("target/bench-data/bench.xar")
est = json.load(open(os.path.join(os.environ["TARGET"], "criterion/read/xar-5MB/new/estimates.json")))
stsc_ms = est["median"]["point_estimate"] / 1e6
lo = est["median"]["confidence_interval"]["lower_bound"] / 1e6
hi = est["median"]["confidence_interval"]["upper_bound"] / 1e6
py = json.load(open("target/xar-compare-python.json"))
print(f"file: target/bench-data/bench.xar, {size / 1e6:.2f} MB, {py['curves']} curves, {py['keys']} keys")
print(f"stsc::read::xar::read   median {stsc_ms:8.2f} ms  (95% CI {lo:.2f}-{hi:.2f} ms, criterion)")
print(f"python {py['python']} xml.etree  median {py['median_ms']:8.2f} ms  (min {py['min_ms']:.2f}, max {py['max_ms']:.2f}, {py['runs']} runs)")
print(f"ratio: stsc is {py['median_ms'] / stsc_ms:.1f}x faster")
# `stsc inspect` as a whole process (start-up, read, curve extremes and
# limits, the report written to a pipe), against xml.etree's parse alone.
for fmt in ["text", "json"]:
    times = []
    for _ in range(int(os.environ["RUNS"])):
        start = time.perf_counter()
        subprocess.run([os.environ["STSC"], "inspect", "--format", fmt, "target/bench-data/bench.xar"],
                       check=True, stdout=subprocess.PIPE)
        times.append(time.perf_counter() - start)
    ms = statistics.median(times) * 1e3
    print(f"stsc inspect --format {fmt:4} (process)  median {ms:8.2f} ms  (min {min(times) * 1e3:.2f}, max {max(times) * 1e3:.2f})")
    print(f"  against xml.etree parse alone {py['parse_median_ms']:.2f} ms (min {py['parse_min_ms']:.2f}): {py['parse_median_ms'] / ms:.1f}x faster")
PY
