#!/usr/bin/env bash
# The farm's overhead: a 240-frame small-format shot (drawings through the shadow group, a PNG
# preview and a two-part EXR a frame) rendered by `kage farm submit` on a one-node Slurm cluster
# started here (scripts/slurm-cluster.sh, stopped on exit), at chunk sizes 1, 8 and 30, against
# `kage render` of the same frames on one machine.
#
# Each farm task renders on one thread (the one CPU Slurm gives it), and the node runs as many
# tasks at once as it has CPUs (SLOTS), so the farm's ideal is the one-thread local render split
# over the slots. Its overhead is the rest of the wall clock, from `farm submit` to the check job
# leaving the queue: Slurm's scheduling, each task's start-up (a shell, kage, loading and hashing
# the graph, the cache's plan) and the check (which decodes every file). Reported per frame and
# per task, in CPU seconds (wall overhead x slots):
#
#   bench/farm.sh [FRAMES] [WIDTH] [HEIGHT] [CHUNKS...]     (defaults 240 320 180 1 8 30)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-240} width=${2:-320} height=${3:-180}
shift $(($# < 3 ? $# : 3))
chunks=("${@:-1 8 30}")
[ $# -gt 0 ] || chunks=(1 8 30)

scripts/setup.sh
cmake --preset release > /dev/null
cmake --build --preset release --target kage make_character > /dev/null
kage=$PWD/build/release/apps/kage/kage
work=$PWD/build/bench-farm/${frames}-${width}x${height}
mkdir -p "$work"
[ -f "$work/frames/walk.$(printf %04d "$frames").png" ] ||
  build/release/examples/make_character "$work/frames" --frames "$frames" --width "$width" --height "$height" > /dev/null

cat > "$work/shot.kage" <<JSON
{"kage": 1, "settings": {"frames": "1-$frames"}, "nodes": {
 "background": {"type": "Constant", "params": {"color": [0.5, 0.5, 0.5], "width": $width, "height": $height}},
 "character": {"type": "Read", "params": {"file": "frames/walk.####.png"}},
 "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
            "params": {"blur_sigma": 2.0, "simplify_sigma": 1.5, "opacity": 0.6,
                       "light_azimuth": {"keys": [[1, -40, "smooth"], [$frames, 40, "linear"]]}}},
 "shadow_over_background": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
 "preview": {"type": "Composite", "inputs": {"A": "character", "B": "shadow_over_background"}},
 "write_layers": {"type": "Write", "inputs": {"in": "character", "in2": "shadow"}, "params": {"file": "layers.####.exr", "layers": "character,shadow"}},
 "write_preview": {"type": "Write", "inputs": {"in": "preview"}, "params": {"file": "preview.####.png"}}
}}
JSON

cluster=$work/slurm
scripts/slurm-cluster.sh stop "$cluster" 2> /dev/null || true
rm -rf "$cluster"
trap 'scripts/slurm-cluster.sh stop "$cluster"' EXIT
eval "$(scripts/slurm-cluster.sh start "$cluster")"
slots=$(sinfo -h -N -o %c | head -n 1)

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }
calc() { awk "BEGIN { printf \"%.3f\", $1 }"; }

rm -rf "$work/local-1" "$work/local-n"
t=$(now); "$kage" render "$work/shot.kage" --threads 1 --output-dir "$work/local-1" > /dev/null; local1=$(elapsed "$t")
t=$(now); "$kage" render "$work/shot.kage" --output-dir "$work/local-n" > /dev/null; localn=$(elapsed "$t")
ideal=$(calc "$local1 / $slots")
echo "$frames frames ${width}x${height}; node: $slots CPUs"
echo "local kage render: ${local1} s on 1 thread ($(calc "$local1 / $frames") s a frame), ${localn} s on every core; farm ideal ${ideal} s"
echo
echo "| chunk | tasks | submit (s) | farm wall (s) | overhead (s) | per frame (CPU s) | per task (CPU s) | check (s) | identical |"
echo "|---|---|---|---|---|---|---|---|---|"
for chunk in "${chunks[@]}"; do
    out=$work/farm-$chunk
    rm -rf "$out"
    t=$(now)
    submitted=$("$kage" farm submit "$work/shot.kage" --chunk "$chunk" --output-dir "$out")
    submit=$(elapsed "$t")
    job=$(echo "$submitted" | sed -n 's/^job //p')
    ids=$(python3 -c 'import json,sys; s=json.load(open(sys.argv[1]))["submissions"][-1]; print(s["array_job"] + "," + s["check_job"])' "$job/job.json")
    while [ -n "$(squeue -h -j "$ids" 2> /dev/null)" ]; do sleep 0.1; done
    wall=$(elapsed "$t")
    tasks=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["chunks"]))' "$job/job.json")
    t=$(now); "$kage" farm check "$job" > /dev/null; check=$(elapsed "$t")
    same=yes
    for f in "$work/local-1"/*; do cmp -s "$f" "$out/$(basename "$f")" || { same=no; break; }; done
    over=$(calc "$wall - $ideal")
    echo "| $chunk | $tasks | $submit | $wall | $over | $(calc "$over * $slots / $frames") | $(calc "$over * $slots / $tasks") | $check | $same |"
done
