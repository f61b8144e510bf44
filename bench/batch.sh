#!/usr/bin/env bash
# batch and io-floor, side by side in one run: a 48-frame 1920 x 1080 shot (PNG drawings in; per
# frame a three-part OpenEXR of character, shadow and preview and a PNG preview out), rendered by
# `kage render` with two frames in flight (the default), four, one (a frame's files still encoded
# side by side), one after the other on one thread (--no-overlap-encode) and without the cache
# plan (--no-plan-cache: results kept until the budget is full), and the same frames only decoded
# and encoded (kage_iofloor, no graph). Prints each
# one's frames per second and kage's ratio to the floor; then linearity: the median of three
# renders of a quarter, half and all the frames, as time per frame; then memory.
#
#   bench/batch.sh [FRAMES] [WIDTH] [HEIGHT]     (defaults 48 1920 1080)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-48} width=${2:-1920} height=${3:-1080}

scripts/setup.sh
cmake --preset release > /dev/null
cmake --build --preset release --target kage make_character kage_iofloor > /dev/null
bin=build/release
work=build/bench-batch/${width}x${height}
mkdir -p "$work"
[ -f "$work/frames/walk.$(printf %04d "$frames").png" ] ||
  "$bin/examples/make_character" "$work/frames" --frames "$frames" --width "$width" --height "$height" > /dev/null

cat > "$work/batch.kage" <<JSON
{"kage": 1, "nodes": {
 "background": {"type": "Constant", "params": {"color": [0.5, 0.5, 0.5], "width": $width, "height": $height}},
 "character": {"type": "Read", "params": {"file": "frames/walk.####.png"}},
 "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
            "params": {"blur_sigma": 2.0, "simplify_sigma": 1.5, "opacity": 0.6,
                       "light_azimuth": {"keys": [[1, -40, "smooth"], [$frames, 40, "linear"]]}}},
 "shadow_over_background": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
 "preview": {"type": "Composite", "inputs": {"A": "character", "B": "shadow_over_background"}},
 "write_layers": {"type": "Write", "inputs": {"in": "character", "in2": "shadow", "in3": "preview"},
                  "params": {"file": "layers.####.exr", "layers": "character,shadow,preview"}},
 "write_preview": {"type": "Write", "inputs": {"in": "preview"}, "params": {"file": "preview.####.png"}}
}}
JSON

seconds() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null; t1=$(date +%s.%N); awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }'; }
fps() { awk -v n="$frames" -v s="$1" 'BEGIN { printf "%.2f", n / s }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }

rm -rf "$work/out-"*
mkdir -p "$work/out-floor"
floor=$(seconds "$bin/bench/kage_iofloor" "$work/frames" "$work/out-floor" "$frames")
render_json() { "$bin/apps/kage/kage" render "$work/batch.kage" --frames "1-$frames" --output-dir "$work/out-overlap" --json > "$work/summary.jsonl"; }
overlap=$(seconds render_json)
four=$(seconds "$bin/apps/kage/kage" render "$work/batch.kage" --frames "1-$frames" --output-dir "$work/out-four" --frames-in-flight 4)
one=$(seconds "$bin/apps/kage/kage" render "$work/batch.kage" --frames "1-$frames" --output-dir "$work/out-one" --frames-in-flight 1)
serial=$(seconds "$bin/apps/kage/kage" render "$work/batch.kage" --frames "1-$frames" --output-dir "$work/out-serial" --no-overlap-encode)
nocache_json() { "$bin/apps/kage/kage" render "$work/batch.kage" --frames "1-$frames" --output-dir "$work/out-nocache" --no-plan-cache --json > "$work/summary-nocache.jsonl"; }
nocache=$(seconds nocache_json)

echo "batch, $frames frames of $width x $height on $(nproc) cores ($(date -u '+%F %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg)):"
printf '  %-34s %7.2f s  %6s frames/s\n' "io-floor (decode + encode only)" "$floor" "$(fps "$floor")"
printf '  %-34s %7.2f s  %6s frames/s  %s x the floor'"'"'s time\n' "kage render" "$overlap" "$(fps "$overlap")" "$(ratio "$overlap" "$floor")"
printf '  %-34s %7.2f s  %6s frames/s  %s x the floor'"'"'s time\n' "kage render --frames-in-flight 4" "$four" "$(fps "$four")" "$(ratio "$four" "$floor")"
printf '  %-34s %7.2f s  %6s frames/s  %s x the floor'"'"'s time\n' "kage render --frames-in-flight 1" "$one" "$(fps "$one")" "$(ratio "$one" "$floor")"
printf '  %-34s %7.2f s  %6s frames/s  %s x the floor'"'"'s time\n' "kage render --no-overlap-encode" "$serial" "$(fps "$serial")" "$(ratio "$serial" "$floor")"
printf '  %-34s %7.2f s  %6s frames/s  %s x the floor'"'"'s time\n' "kage render --no-plan-cache" "$nocache" "$(fps "$nocache")" "$(ratio "$nocache" "$floor")"

# Linearity: time per frame at a quarter, half and all the frames (median of three renders each).
median3() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
declare -A per med
for n in $((frames / 4)) $((frames / 2)) "$frames"; do
  runs=()
  for _ in 1 2 3; do
    rm -rf "$work/out-lin"
    runs+=("$(seconds "$bin/apps/kage/kage" render "$work/batch.kage" --frames "1-$n" --output-dir "$work/out-lin")")
  done
  t=$(median3 "${runs[@]}")
  med[$n]=$t
  per[$n]=$(awk -v s="$t" -v n="$n" 'BEGIN { printf "%.4f", s / n }')
  printf '  linearity: %3d frames  %6.2f s (runs %s)  %.3f s/frame\n' "$n" "$t" "${runs[*]}" "${per[$n]}"
done
echo "  time per frame at $((frames / 4)) and $((frames / 2)) frames: $(ratio "${per[$((frames / 4))]}" "${per[$frames]}") x and $(ratio "${per[$((frames / 2))]}" "${per[$frames]}") x that at $frames"
# Linear means time = start-up + frames x cost per frame: the least-squares line through the three
# medians, and how far each lies from it.
awk -v n1=$((frames / 4)) -v t1="${med[$((frames / 4))]}" -v n2=$((frames / 2)) -v t2="${med[$((frames / 2))]}" -v n3="$frames" -v t3="${med[$frames]}" 'BEGIN {
  mn = (n1 + n2 + n3) / 3; mt = (t1 + t2 + t3) / 3
  r = ((n1 - mn) * (t1 - mt) + (n2 - mn) * (t2 - mt) + (n3 - mn) * (t3 - mt)) / ((n1 - mn) ^ 2 + (n2 - mn) ^ 2 + (n3 - mn) ^ 2)
  c = mt - r * mn; worst = 0
  split(n1 " " n2 " " n3, n, " "); split(t1 " " t2 " " t3, t, " ")
  for (i = 1; i <= 3; ++i) { d = (t[i] - (c + r * n[i])) / t[i]; if (d < 0) d = -d; if (d > worst) worst = d }
  printf "  linear fit: %.2f s start-up + %.3f s a frame; the medians lie within %.1f %% of it\n", c, r, 100 * worst }'
# Memory: the --json summary's peak resident set beside the cache's peak and budget.
python3 - "$work/summary.jsonl" "$work/summary-nocache.jsonl" <<'PY'
import json, sys
last = lambda path: [json.loads(l) for l in open(path) if l.strip()][-1]
mib = lambda b: b / 2**20
for name, path in (("kage render", sys.argv[1]), ("--no-plan-cache", sys.argv[2])):
    s = last(path)
    print("  memory, %s: peak RSS %.0f MiB, cache peak %.0f MiB (budget %.0f MiB)" % (name, mib(s["peak_rss_bytes"]), mib(s["cache_peak_bytes"]), mib(s["cache_budget_bytes"])))
s = last(sys.argv[1])
own = sorted(s["node_seconds"].items(), key=lambda kv: -kv[1])
print("  where the graph's time went (own seconds, all frames): " + ", ".join("%s %.2f" % kv for kv in own))
print("  encoding and writing (on its own thread, beside the next frame): " + ", ".join("%s %.2f" % kv for kv in sorted(s["write_seconds"].items())))
PY
