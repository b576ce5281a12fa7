#!/usr/bin/env bash
# Rebuilds the shipped place-recognition vocabulary, models/orb_vocabulary.tnxv: records four
# simulator sequences of the shipped worlds (random walks, 90 s each, one at night) and trains a
# k = 16, L = 3 vocabulary tree on every 5th frame. Run from the repository root after building:
#   bash tools/build_vocabulary.sh [build/tenax] [out/vocdata]
set -euo pipefail
TENAX=${1:-build/tenax}
DATA=${2:-out/vocdata}
mkdir -p "$DATA"
"$TENAX" simulate --world default --seconds 90 --seed 11 --no-depth --out "$DATA/default"
"$TENAX" simulate --world corridor --seconds 90 --seed 11 --no-depth --out "$DATA/corridor"
"$TENAX" simulate --world two_rooms --seconds 90 --seed 11 --no-depth --out "$DATA/two_rooms"
"$TENAX" simulate --world default --seconds 90 --lighting night --seed 12 --no-depth --out "$DATA/default_night"
"$TENAX" vocabulary build --branching 16 --levels 3 --every 5 --seed 1 \
  --dataset "tum:$DATA/default" --dataset "tum:$DATA/corridor" --dataset "tum:$DATA/two_rooms" \
  --dataset "tum:$DATA/default_night" --out models/orb_vocabulary.tnxv
