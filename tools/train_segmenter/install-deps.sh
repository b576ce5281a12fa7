#!/usr/bin/env bash
# Debian packages for training the ground segmenter (an offline tool; the runtime needs none of
# them: it runs the exported ONNX model through OpenCV's dnn module). Idempotent, non-interactive.
set -euo pipefail
PACKAGES=(python3 python3-numpy python3-torch python3-onnx python3-pil)
SUDO=""
[[ "$(id -u)" -ne 0 ]] && SUDO="sudo"
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "train_segmenter/install-deps: all packages already installed"
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
