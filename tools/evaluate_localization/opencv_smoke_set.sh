#!/bin/sh
# A tiny real-image set for a smoke test of `evaluate_localization images`: pairs of photographs
# of the same scene that Debian's opencv-doc package ships (Apache-2.0), one of each pair as the
# map, the other as the query. Not a place-recognition benchmark (the scenes are objects and
# planar pictures, not rooms); it only shows the mode runs on real images and how it scores.
#   tools/evaluate_localization/opencv_smoke_set.sh OUT_DIR [DATA_DIR]
#   evaluate_localization images --map OUT_DIR/map --queries OUT_DIR/queries --truth OUT_DIR/truth.csv
set -eu
out=${1:?usage: opencv_smoke_set.sh OUT_DIR [DATA_DIR]}
data=${2:-/usr/share/doc/opencv-doc/examples/data}
mkdir -p "$out/map" "$out/queries"
echo "query,map" > "$out/truth.csv"
pair() {  # query map
  ln -sf "$data/$2" "$out/map/$2"
  ln -sf "$data/$1" "$out/queries/$1"
  echo "$1,$2" >> "$out/truth.csv"
}
pair graf3.png graf1.png
pair box_in_scene.png box.png
pair leuvenB.jpg leuvenA.jpg
pair aloeR.jpg aloeL.jpg
pair left02.jpg left01.jpg
pair basketball2.png basketball1.png
pair rubberwhale2.png rubberwhale1.png
pair Blender_Suzanne2.jpg Blender_Suzanne1.jpg
pair aero3.jpg aero1.jpg
ln -sf "$data/right01.jpg" "$out/queries/right01.jpg"
echo "right01.jpg,left01.jpg" >> "$out/truth.csv"
