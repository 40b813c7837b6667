#!/usr/bin/env bash
# Renders an SVG or HTML picture written by `stsc plot` to a PNG with
# headless Chromium (Debian: `apt-get install chromium`).
#
#   scripts/render-plots.sh INPUT.svg|INPUT.html OUTPUT.png [WIDTHxHEIGHT]
#
# The window size defaults to the SVG's own size, or for an HTML page to the
# width of its pictures and the sum of their heights plus room for the
# summary table. Set CHROMIUM to use another binary. With optipng installed
# the PNG is recompressed losslessly (about 20 % smaller).
set -euo pipefail

usage() {
    echo "usage: $0 INPUT.svg|INPUT.html OUTPUT.png [WIDTHxHEIGHT]" >&2
    exit 2
}

[[ $# -ge 2 && $# -le 3 ]] || usage
input=$1
output=$2
size=${3:-}

if [[ ! -f $input ]]; then
    echo "error: \`$input\` is not a file" >&2
    exit 2
fi
case $output in
    *.png) ;;
    *) echo "error: the output \`$output\` must end in .png" >&2; exit 2 ;;
esac

chromium=${CHROMIUM:-}
if [[ -z $chromium ]]; then
    for candidate in chromium chromium-browser google-chrome; do
        if command -v "$candidate" >/dev/null 2>&1; then
            chromium=$candidate
            break
        fi
    done
fi
if [[ -z $chromium ]] || ! command -v "$chromium" >/dev/null 2>&1; then
    echo "error: chromium is not installed (Debian: apt-get install -y chromium), or set CHROMIUM=/path/to/it" >&2
    exit 3
fi

# "WIDTH HEIGHT" of every <svg> start tag, in px, one per line.
svg_sizes() {
    grep -o '<svg [^>]*>' "$1" | while read -r tag; do
        w=$(sed -n 's/.* width="\([0-9.]*\)".*/\1/p' <<<" $tag")
        h=$(sed -n 's/.* height="\([0-9.]*\)".*/\1/p' <<<" $tag")
        if [[ -n $w && -n $h ]]; then echo "$w $h"; fi
    done
}

if [[ -z $size ]]; then
    case $input in
        *.svg)
            read -r w h < <(svg_sizes "$input" | head -n 1) || true
            [[ -n ${w:-} && -n ${h:-} ]] || { echo "error: no width/height on the <svg> of \`$input\`; pass WIDTHxHEIGHT" >&2; exit 2; }
            size="$(printf '%.0f' "$w")x$(printf '%.0f' "$h")"
            ;;
        *.html | *.htm)
            total=$(svg_sizes "$input" | awk '{ h += $2; if ($1 > w) w = $1 } END { printf "%d %d", w + 60, h + 420 }')
            read -r w h <<<"$total"
            [[ $w -gt 60 ]] || { w=1300; h=2400; }
            size="${w}x${h}"
            ;;
        *) echo "error: \`$input\` is neither .svg nor .html" >&2; exit 2 ;;
    esac
fi
if [[ ! $size =~ ^[0-9]+x[0-9]+$ ]]; then
    echo "error: the size must look like 1300x1800, got \`$size\`" >&2
    exit 2
fi

abs_input=$(cd "$(dirname "$input")" && pwd)/$(basename "$input")
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
out_dir=$(cd "$(dirname "$output")" && pwd)
out_abs=$out_dir/$(basename "$output")
rm -f "$out_abs"

"$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --hide-scrollbars --force-device-scale-factor=1 \
    --user-data-dir="$profile" --window-size="${size/x/,}" \
    --screenshot="$out_abs" "file://$abs_input" >"$profile/chromium.log" 2>&1 || true

if [[ ! -s $out_abs ]]; then
    echo "error: chromium wrote no screenshot; its log:" >&2
    tail -n 20 "$profile/chromium.log" >&2
    exit 1
fi
# Lossless recompression, when optipng is there (Debian: apt-get install
# optipng); RENDER_NO_OPTIPNG=1 skips it.
if [[ ${RENDER_NO_OPTIPNG:-} != 1 ]] && command -v optipng >/dev/null 2>&1; then
    optipng -quiet -o2 "$out_abs"
fi
echo "rendered \`$input\` to \`$output\` ($size)" >&2
