#!/usr/bin/env bash
# peers: the canonical shadow job, done by kage and by its peers (oiiotool, ImageMagick, G'MIC) on
# the same frames in one run. Prints each one's seconds per frame and frames per second, and kage's
# throughput ratio to each peer and to the fastest of them.
#
#   bench/peers.sh [FRAMES] [WIDTH] [HEIGHT]     (defaults 24 1920 1080)
#
# The job, per frame: read the character PNG (make_character's walk); simplify its alpha (Gaussian of
# sigma S = 3, then a threshold at 0.5); cast it from a point light onto a level floor (declination
# 90); blur the shadow (sigma B = 4); composite a uniform 0.5 linear grey background, the black shadow
# at 50 % opacity over it, and the character over that; write a half-float, ZIP-compressed RGBA
# OpenEXR (ImageMagick and G'MIC write RGB without the, here opaque, alpha; G'MIC's writer knows
# only half PIZ). For a level floor the cast shadow is exactly a planar homography of the alpha;
# bench/peers_homography.py computes it from shared/shadow-model.md's formulas for the light, camera
# and ground used here, and the peers apply it:
#   kage      the shadow group (nodes/shadow.kage) with light_position, ground_row, camera_distance
#             and horizon_row given explicitly; AlphaSimplify's anti-aliased threshold
#             clamp(0.5 + (B - 0.5) / |grad B|); a shadow map; one `kage render` over all frames.
#   oiiotool  --convolve with separable, sampled Gaussian kernel images (truncated at ceil(4 sigma),
#             made by the helper: --kernel gaussian WxH is a Gaussian of sigma W/4 cut at 2 sigma),
#             levels as --mulc/--addc/--clamp, --warp:filter=triangle with the 3 x 3 matrix, --over
#             twice.
#   magick    ImageMagick 6 convert: -blur RxS on the extracted alpha (R = ceil(4 sigma)), -level,
#             -distort Perspective with four point pairs (-filter point -interpolate bilinear: a
#             bilinear lookup, not the default EWA), -blur, CopyOpacity, -compose over twice.
#   gmic      G'MIC: blur S,0,1 (its recursive Gaussian, zero boundary), levels as mul/add/cut, warp by the
#             inverse homography as a backward-absolute field built from a per-pixel expression
#             (linear interpolation, zero outside), blur B,0,1, then "over" written as arithmetic.
# The peers' threshold is a steep levels: clamp(0.5 + k (B - 0.5)) with k = sqrt(2 pi) S, which is
# kage's 1 / |grad B| on a straight edge. Colour: kage reads the sRGB PNG into linear premultiplied
# float; oiiotool reads it premultiplied and --colorconvert:unpremult=1 sRGB linear; ImageMagick
# -colorspace RGB; G'MIC srgb2rgb on the colour; all composite in linear light.
#
# Before timing, frame 1 of each peer is checked against kage: the IoU of the shadow masks (coverage
# >= 0.5) and the mean |difference| of the coverage over their union, and the mean |difference| of the
# final composites; a peer beyond the tolerances below is reported and not timed.
# Timing: kage renders all frames in one process (its own threads, all cores); each peer runs one
# process per frame, $(nproc) processes at a time (PEERS_JOBS overrides), which is its best throughput.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-24} width=${2:-1920} height=${3:-1080}
simplify_sigma=3 blur_sigma=4 opacity=0.5
# agreement tolerances: shared/shadow-model.md's own for the shadow (IoU, mean |ds| over the union),
# and a mean |difference| of the linear composites
min_iou=0.98 max_mad=0.02 max_image_diff=0.005
jobs=${PEERS_JOBS:-$(nproc)}

# kage's packages, the peers and the helper's Python modules, installed when missing
# (libmagickcore-6.q16-6-extra holds ImageMagick 6's OpenEXR coder, only recommended by imagemagick)
scripts/setup.sh openimageio-tools imagemagick libmagickcore-6.q16-6-extra gmic python3 python3-numpy python3-openimageio
# PEERS_SKIP_BUILD=1 skips the build (when it is known done, or while another build must not be
# disturbed)
if [ -z "${PEERS_SKIP_BUILD:-}" ]; then
  cmake --preset release > /dev/null
  cmake --build --preset release --target kage make_character > /dev/null
fi
bin=build/release
py=/usr/bin/python3   # Debian's, which has python3-numpy and python3-openimageio
helper=bench/peers_homography.py
magick=$(command -v convert-im6.q16 || echo /usr/bin/convert)
work=build/bench-peers/${width}x${height}
mkdir -p "$work"
work=$(cd "$work" && pwd)
[ -f "$work/frames/walk.$(printf %04d "$frames").png" ] ||
  "$bin/examples/make_character" "$work/frames" --frames "$frames" --width "$width" --height "$height" > /dev/null

# the geometry and its homography, from frame 1 (ground_row is frame 1's automatic one, made explicit)
ground_row="" camera_distance="" horizon_row="" light_position="" oiio_warp="" im_points="" gmic_field="" homography="" shadow_box=""
eval "$("$py" "$helper" setup "$width" "$height" "$work/frames/walk.0001.png")"
rs=$("$py" "$helper" kernel "$simplify_sigma" "$work/ks_h.exr" "$work/ks_v.exr")
rb=$("$py" "$helper" kernel "$blur_sigma" "$work/kb_h.exr" "$work/kb_v.exr")
read -r slope lo hi < <(awk -v s="$simplify_sigma" 'BEGIN { k = sqrt(2 * 3.141592653589793) * s;
  printf "%.6f %.6f %.6f\n", k, 0.5 - 0.5 / k, 0.5 + 0.5 / k }')
offset=$(awk -v k="$slope" 'BEGIN { printf "%.6f", 0.5 - 0.5 * k }')

graph() {  # $1: the graph file; $2: non-empty to write the shadow layer too (the check)
  local extra=""
  [ -z "${2:-}" ] || extra='"write_shadow": {"type": "Write", "inputs": {"in": "shadow"}, "params": {"file": "shadow.####.exr", "data_type": "half", "compression": "zip"}},'
  cat > "$1" <<JSON
{"kage": 1, "nodes": {
 "background": {"type": "Constant", "params": {"color": [0.5, 0.5, 0.5], "width": $width, "height": $height}},
 "character": {"type": "Read", "params": {"file": "frames/walk.####.png"}},
 "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
            "params": {"simplify_sigma": $simplify_sigma, "blur_sigma": $blur_sigma, "opacity": $opacity,
                       "light_type": "point", "light_position": $light_position, "declination": 90,
                       "ground_row": $ground_row, "camera_distance": $camera_distance, "horizon_row": $horizon_row}},
 "shadow_over_background": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
 "preview": {"type": "Composite", "inputs": {"A": "character", "B": "shadow_over_background"}},
 $extra
 "write_preview": {"type": "Write", "inputs": {"in": "preview"}, "params": {"file": "preview.####.exr", "data_type": "half", "compression": "zip"}}
}}
JSON
}
graph "$work/peers.kage"
graph "$work/check.kage" shadow

# one frame of each peer: frame_TOOL F OUT [SHADOW_OUT]
frame_oiiotool() {
  local in; in=$(printf '%s/frames/walk.%04d.png' "$work" "$1")
  oiiotool "$in" --colorconvert:unpremult=1 sRGB linear --label character \
    --ch A "$work/ks_h.exr" --convolve "$work/ks_v.exr" --convolve \
    --mulc "$slope" --addc "$offset" --clamp:min=0:max=1 \
    --warp:filter=triangle "$oiio_warp" \
    "$work/kb_h.exr" --convolve "$work/kb_v.exr" --convolve \
    --mulc "$opacity" --ch "R=0.0,G=0.0,B=0.0,A=A" ${3:+-o "$3"} \
    --pattern constant:color=0.5,0.5,0.5,1 "${width}x${height}" 4 --over \
    character --swap --over \
    -d half --compression zip -o "$2"
}
frame_magick() {
  local in; in=$(printf '%s/frames/walk.%04d.png' "$work" "$1")
  # (-composite takes exactly two images here: with a third it would be a mask)
  "$magick" "$in" -colorspace RGB -write mpr:character \
    -alpha extract -blur "${rs}x${simplify_sigma}" -level "$(awk -v a="$lo" -v b="$hi" 'BEGIN { printf "%.4f%%,%.4f%%", 100 * a, 100 * b }')" \
    -virtual-pixel black -filter point -interpolate bilinear -distort Perspective "$im_points" \
    -blur "${rb}x${blur_sigma}" -evaluate multiply "$opacity" \
    \( -size "${width}x${height}" xc:black \) +swap -alpha off -compose CopyOpacity -composite \
    ${3:+-write "$3"} \
    \( -size "${width}x${height}" xc:"gray(50%)" -set colorspace RGB \) +swap -compose over -composite \
    mpr:character -compose over -composite \
    -compress Zip "$2"
}
frame_gmic() {
  local in; in=$(printf '%s/frames/walk.%04d.png' "$work" "$1")
  # [0] linear colour (straight), [1] alpha, [2] shadow coverage
  gmic -v -1 "$in" split_opacity srgb2rgb[0] div 255 \
    +blur[1] "$simplify_sigma,0,1" mul[2] "$slope" add[2] "$offset" cut[2] 0,1 \
    "$width,$height,1,2,$gmic_field" warp[2] [3],0,1,0 rm[3] \
    blur[2] "$blur_sigma,0,1" \
    ${3:++mul[2] $opacity o[3] $3 rm[3]} \
    mul[2] "$(awk -v o="$opacity" 'BEGIN { print -0.5 * o }')" add[2] 0.5 \
    mul[0] [1] mul[1] -1 add[1] 1 mul[1] [2] rm[2] add[0] [1] rm[1] \
    o "$2"
}

exr_in() { printf '%s' "$1" | sed 's/####/%04d/'; }
seconds() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null; t1=$(date +%s.%N); awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'; }
run_peer() {  # all frames of one peer, $jobs at a time
  local tool=$1 out=$2
  export -f "frame_$tool"
  export work width height simplify_sigma blur_sigma opacity slope offset lo hi rs rb oiio_warp im_points gmic_field magick
  seq 1 "$frames" | xargs -P "$jobs" -I{} bash -c "frame_$tool {} \"\$(printf '$out/frame.%04d.exr' {})\""
}

# 1. agreement on frame 1
rm -rf "$work/out-"* "$work/check"
mkdir -p "$work/check"
"$bin/apps/kage/kage" render "$work/check.kage" --frames 1 --output-dir "$work/check/kage" > /dev/null
echo "peers: $frames frames of $width x $height on $(nproc) cores ($(date -u '+%F %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg))"
echo "  job: simplify sigma $simplify_sigma (peers: levels slope $slope), point light $light_position, ground_row $ground_row,"
echo "       camera_distance $camera_distance, horizon_row $horizon_row, declination 90, blur sigma $blur_sigma, shadow opacity $opacity"
echo "  homography (layer image -> shadow, row-major): $homography"
echo "  frame 1's shadow of the character's box: $shadow_box"
echo "  agreement with kage on frame 1 (shadow masks at coverage 0.5; tolerance IoU >= $min_iou, mean |ds| over the union <= $max_mad,"
echo "  composite mean |d| <= $max_image_diff):"
agreed=()
for tool in oiiotool magick gmic; do
  mkdir -p "$work/check/$tool"
  "frame_$tool" 1 "$work/check/$tool/frame.0001.exr" "$work/check/$tool/shadow.0001.exr" > "$work/check/$tool/log" 2>&1 || true
  if [ ! -f "$work/check/$tool/frame.0001.exr" ]; then
    printf '    %-9s failed to run (%s); not timed\n' "$tool" "$(tail -n 3 "$work/check/$tool/log" | tr '\n' ' ')"
    continue
  fi
  read -r iou mad smax < <("$py" "$helper" shadow "$work/check/kage/shadow.0001.exr" "$work/check/$tool/shadow.0001.exr" "$opacity")
  read -r dmean dmax < <("$py" "$helper" image "$work/check/kage/preview.0001.exr" "$work/check/$tool/frame.0001.exr")
  ok=$(awk -v i="$iou" -v m="$mad" -v d="$dmean" -v I="$min_iou" -v M="$max_mad" -v D="$max_image_diff" 'BEGIN { print (i >= I && m <= M && d <= D) ? "ok" : "DISAGREES" }')
  printf '    %-9s IoU %s  mean |ds| %s (max %s)  composite mean |d| %s (max %s)  %s\n' "$tool" "$iou" "$mad" "$smax" "$dmean" "$dmax" "$ok"
  [ "$ok" = ok ] && agreed+=("$tool")
done

# 2. timing
mkdir -p "$work/out-kage"
kage_s=$(seconds "$bin/apps/kage/kage" render "$work/peers.kage" --frames "1-$frames" --output-dir "$work/out-kage")
# the same without the cache plan (results kept until the budget is full), for comparison
rm -rf "$work/out-kage-kept"
kept_s=$(seconds "$bin/apps/kage/kage" render "$work/peers.kage" --frames "1-$frames" --output-dir "$work/out-kage-kept" --no-plan-cache)
declare -A peer_s
for tool in "${agreed[@]}"; do
  mkdir -p "$work/out-$tool"
  peer_s[$tool]=$(seconds run_peer "$tool" "$work/out-$tool")
done

per_frame() { awk -v s="$1" -v n="$frames" 'BEGIN { printf "%.3f", s / n }'; }
fps() { awk -v s="$1" -v n="$frames" 'BEGIN { printf "%.2f", n / s }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }
echo "  time, $frames frames, EXR out: kage, oiiotool RGBA half ZIP; ImageMagick RGB half ZIP; G'MIC RGB half PIZ (its only choice):"
printf '    %-34s %8s s  %7s s/frame  %6s frames/s\n' "kage render (1 process, $(nproc) threads)" "$kage_s" "$(per_frame "$kage_s")" "$(fps "$kage_s")"
printf '    %-34s %8s s  %7s s/frame  %6s frames/s\n' "kage render --no-plan-cache" "$kept_s" "$(per_frame "$kept_s")" "$(fps "$kept_s")"
fastest=""
for tool in "${agreed[@]}"; do
  s=${peer_s[$tool]}
  printf '    %-34s %8s s  %7s s/frame  %6s frames/s  kage %sx its throughput\n' "$tool ($jobs processes at a time)" "$s" "$(per_frame "$s")" "$(fps "$s")" "$(ratio "$s" "$kage_s")"
  if [ -z "$fastest" ] || awk -v a="$s" -v b="${peer_s[$fastest]}" 'BEGIN { exit !(a < b) }'; then fastest=$tool; fi
done
[ -n "$fastest" ] && echo "  kage / fastest peer ($fastest): $(ratio "${peer_s[$fastest]}" "$kage_s")x the throughput"
true
