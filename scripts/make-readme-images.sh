#!/usr/bin/env bash
# Renders the README's pictures into docs/images/: the example shot, the multiplane shot, Fig. 6 (light, ground and
# declination edits) and Fig. 11 (detailed against simplified and blurred), as contact sheets;
# and kage-view editing the example shot.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/render-example.sh --frames 1,8,16,22 > /dev/null
kage=build/release/apps/kage/kage
out=render/figures
"$kage" render examples/fig6.kage --output-dir "$out" > /dev/null
"$kage" render examples/fig11.kage --output-dir "$out" > /dev/null
"$kage" render examples/fig9.kage --output-dir "$out" > /dev/null
# The second character of examples/two_characters.kage: 300 pixels behind, drawn smaller, its feet
# where the ground at that depth is seen.
[ -f examples/frames/far.0024.png ] || build/release/examples/make_character examples/frames --name far --feet 401 --size 84 --start 45 > /dev/null
"$kage" render examples/two_characters.kage --frames 8 --output-dir "$out" > /dev/null
"$kage" render examples/receivers.kage --frames 8 --output-dir "$out" > /dev/null
cmake --build --preset release --target make_stairs > /dev/null
[ -f examples/frames/stairs_depth.exr ] || build/release/examples/make_stairs examples/frames > /dev/null
"$kage" render examples/stairs.kage --frames 8 --output-dir "$out" > /dev/null
mkdir -p docs/images
oiiotool render/example/preview.0001.png render/example/preview.0008.png render/example/preview.0016.png render/example/preview.0022.png \
  --mosaic:pad=4 2x2 --resize 960x0 -o docs/images/shot.png
# The multiplane shot's first and last rendered frames side by side: the parallax of the pan.
oiiotool render/multiplane/multiplane.0001.png render/multiplane/multiplane.0022.png --mosaic:pad=4 2x1 --resize 960x0 --ch R,G,B \
  -o docs/images/multiplane.png
oiiotool render/example/character.0016.png --ch A,A,A,A=1 render/example/shadow.0016.png --ch A,A,A,A=1 render/example/preview.0016.png \
  --mosaic:pad=4 3x1 --resize 960x0 -o docs/images/layers.png
oiiotool "$out"/fig6_default.png "$out"/fig6_light.png "$out"/fig6_ground.png "$out"/fig6_declination.png \
  --mosaic:pad=4 2x2 --resize 960x0 -o docs/images/fig6.png
oiiotool "$out"/fig11_detailed.png "$out"/fig11_simplified.png --mosaic:pad=4 2x1 --resize 960x0 -o docs/images/fig11.png
"$kage" render examples/shaping.kage --frames 1 --output-dir "$out" > /dev/null
oiiotool "$out"/shaping_plain.0001.png "$out"/shaping_local_blur.0001.png "$out"/shaping_lattice.0001.png "$out"/shaping_all.0001.png \
  --mosaic:pad=4 2x2 --resize 960x0 -o docs/images/shaping.png
for kind in overhead wall; do
  oiiotool "$out"/fig9_$kind.0001.png "$out"/fig9_$kind.0008.png "$out"/fig9_$kind.0018.png "$out"/fig9_$kind.0021.png \
    --mosaic:pad=4 4x1 --resize 960x0 -o docs/images/fig9_$kind.png
done
oiiotool "$out"/fig9_overhead.0008.png --cut 240x120+240+380 "$out"/fig9_overhead.0018.png --cut 360x120+380+400 \
  --mosaic:pad=4 2x1 -o docs/images/fig9_overhead_detail.png
cp "$out"/two_characters.0008.png docs/images/two_characters.png
cp "$out"/receivers.0008.png docs/images/receivers.png
cp "$out"/stairs.0008.png docs/images/stairs.png
# kage-view editing the example shot, drawn by its scripted mode in a virtual X server.
cmake --build --preset release --target kage-view > /dev/null
xvfb-run -a -s "-screen 0 1600x1000x24" build/release/apps/kage-view/kage-view examples/shot.kage \
  --script examples/kage-view-demo.txt --screenshot "$out"/kage-view.png
oiiotool "$out"/kage-view.png --resize 1200x0 -o docs/images/kage-view.png
ls -l docs/images
