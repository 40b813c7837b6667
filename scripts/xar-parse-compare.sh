#!/usr/bin/env bash
# Times stsc's `.xar` reader against a Python `xml.etree` reader of the same
# file, side by side (docs/performance.md, "Reading a 5 MB .xar").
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
cargo bench --bench pipeline -- 'read/xar-5MB' --warm-up-time 2 --measurement-time 10 >target/xar-compare-bench.log 2>&1 ||
  { cat target/xar-compare-bench.log >&2; exit 1; }
python3 scripts/xar_etree_reader.py target/bench-data/bench.xar "$runs" >target/xar-compare-python.json
python3 - <<'PY'
import json, os
size = os.path.getsize("target/bench-data/bench.xar")
est = json.load(open("target/criterion/read/xar-5MB/new/estimates.json"))
stsc_ms = est["median"]["point_estimate"] / 1e6
lo = est["median"]["confidence_interval"]["lower_bound"] / 1e6
hi = est["median"]["confidence_interval"]["upper_bound"] / 1e6
py = json.load(open("target/xar-compare-python.json"))
print(f"file: target/bench-data/bench.xar, {size / 1e6:.2f} MB, {py['curves']} curves, {py['keys']} keys")
print(f"stsc::read::xar::read   median {stsc_ms:8.2f} ms  (95% CI {lo:.2f}-{hi:.2f} ms, criterion)")
print(f"python {py['python']} xml.etree  median {py['median_ms']:8.2f} ms  (min {py['min_ms']:.2f}, max {py['max_ms']:.2f}, {py['runs']} runs)")
print(f"ratio: stsc is {py['median_ms'] / stsc_ms:.1f}x faster")
PY
