#!/usr/bin/env python3
"""Trains tenax's ground segmenter: a small U-Net (3 levels, 10-20-40 channels by default, batch norm,
nearest-neighbour upsampling) on images and true ground masks rendered by `tenax segment render`
from generated worlds, and exports it to ONNX (opset 11) for OpenCV's dnn module.

Model contract (what tenax's `cnn` segmenter assumes):
  input  "image":  1 x 3 x H x W float32, RGB, values in [0, 1]  (H, W = the training size)
  output "logits": 1 x 2 x H x W float32, class 0 = not ground, class 1 = ground

Usage (the exact commands that made models/ground_unet.onnx and models/ground_unet_varied.onnx are
in their .json files):
  build/tenax segment render --worlds 48 --frames-per-world 50 --seed 1000 --out out/segdata
  /usr/bin/python3 tools/train_segmenter/train.py --data out/segdata --out models/ground_unet.onnx \
      --steps 3000 --batch 12 --seed 7
  # the varied model: surfaces also MuJoCo builtin textures or plain colours
  build/tenax segment render --worlds 80 --frames-per-world 50 --seed 1000 --builtin-textures 0.3 --out out/segdata_varied
  /usr/bin/python3 tools/train_segmenter/train.py --data out/segdata_varied --out models/ground_unet_varied.onnx \
      --steps 6000 --batch 12 --seed 7
"""

import argparse
import json
import os
import random
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from PIL import Image


def conv_block(cin, cout):
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class GroundUNet(nn.Module):
    def __init__(self, c=(10, 20, 40)):
        super().__init__()
        self.enc1 = conv_block(3, c[0])
        self.enc2 = conv_block(c[0], c[1])
        self.enc3 = conv_block(c[1], c[2])
        self.dec2 = conv_block(c[2] + c[1], c[1])
        self.dec1 = conv_block(c[1] + c[0], c[0])
        self.head = nn.Conv2d(c[0], 2, 1)

    def forward(self, x):
        e1 = self.enc1(x)
        e2 = self.enc2(F.max_pool2d(e1, 2))
        e3 = self.enc3(F.max_pool2d(e2, 2))
        d2 = self.dec2(torch.cat([F.interpolate(e3, scale_factor=2.0, mode="nearest"), e2], 1))
        d1 = self.dec1(torch.cat([F.interpolate(d2, scale_factor=2.0, mode="nearest"), e1], 1))
        return self.head(d1)


def load_dataset(root):
    """Reads index.txt of `tenax segment render`; returns images (N,H,W,3 uint8 RGB), masks
    (N,H,W uint8 0/1) and the world seed of each frame."""
    images, masks, worlds = [], [], []
    with open(os.path.join(root, "index.txt")) as f:
        for number, line in enumerate(f, 1):
            if line.startswith("#") or not line.strip():
                continue
            fields = line.split()
            if len(fields) < 3:
                sys.exit(f"{root}/index.txt:{number}: expected 'image mask world_seed ...'")
            images.append(np.asarray(Image.open(os.path.join(root, fields[0])).convert("RGB")))
            masks.append((np.asarray(Image.open(os.path.join(root, fields[1])).convert("L")) > 127).astype(np.uint8))
            worlds.append(int(fields[2]))
    if not images:
        sys.exit(f"{root}/index.txt: no frames")
    return np.stack(images), np.stack(masks), np.array(worlds)


def augment(batch_img, batch_mask, rng):
    """Flips, brightness/contrast/colour jitter and noise, so that lighting and surface colours the
    renderer did not produce are still segmented."""
    x = batch_img.astype(np.float32) / 255.0
    m = batch_mask.copy()
    for i in range(len(x)):
        if rng.random() < 0.5:
            x[i] = x[i][:, ::-1]
            m[i] = m[i][:, ::-1]
        gain = rng.uniform(0.35, 1.6)
        bias = rng.uniform(-0.08, 0.08)
        colour = rng.uniform(0.8, 1.2, size=3)
        x[i] = x[i] * gain * colour + bias
        x[i] += rng.normal(0.0, rng.uniform(0.0, 0.03), size=x[i].shape)
    return np.clip(x, 0.0, 1.0), m


def iou(pred, truth):
    inter = np.logical_and(pred, truth).sum()
    union = np.logical_or(pred, truth).sum()
    return float(inter) / max(float(union), 1.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="output folder of `tenax segment render`")
    ap.add_argument("--out", required=True, help="ONNX file to write")
    ap.add_argument("--steps", type=int, default=2500)
    ap.add_argument("--batch", type=int, default=12)
    ap.add_argument("--lr", type=float, default=3e-3)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--val-worlds", type=int, default=6, help="worlds held out for validation (the last ones)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--channels", default="10,20,40", help="channels of the three levels")
    args = ap.parse_args()

    torch.manual_seed(args.seed)
    random.seed(args.seed)
    rng = np.random.default_rng(args.seed)
    torch.set_num_threads(args.threads)

    images, masks, worlds = load_dataset(args.data)
    seeds = sorted(set(worlds.tolist()))
    val_seeds = set(seeds[-args.val_worlds:]) if args.val_worlds > 0 else set()
    val = np.array([w in val_seeds for w in worlds])
    train_idx, val_idx = np.where(~val)[0], np.where(val)[0]
    h, w = images.shape[1], images.shape[2]
    print(f"{len(train_idx)} training frames from {len(seeds) - len(val_seeds)} worlds, "
          f"{len(val_idx)} validation frames from {len(val_seeds)} worlds, {w}x{h}", flush=True)

    channels = tuple(int(x) for x in args.channels.split(","))
    if len(channels) != 3:
        sys.exit("--channels takes three numbers, e.g. 10,20,40")
    model = GroundUNet(channels)
    opt = torch.optim.Adam(model.parameters(), lr=args.lr)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=args.lr, total_steps=args.steps, pct_start=0.1)
    ground_fraction = masks[train_idx].mean()
    weight = torch.tensor([1.0, 1.0], dtype=torch.float32)
    t0 = time.time()
    for step in range(1, args.steps + 1):
        model.train()
        pick = rng.choice(train_idx, size=args.batch, replace=False)
        x, m = augment(images[pick], masks[pick], rng)
        xt = torch.from_numpy(np.ascontiguousarray(x.transpose(0, 3, 1, 2)))
        mt = torch.from_numpy(np.ascontiguousarray(m)).long()
        loss = F.cross_entropy(model(xt), mt, weight=weight)
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        if step % 100 == 0 or step == args.steps:
            print(f"step {step}/{args.steps} loss {loss.item():.4f} ({time.time() - t0:.0f} s)", flush=True)

    model.eval()
    ious = {"day": [], "night": []}
    lighting = {}
    with open(os.path.join(args.data, "index.txt")) as f:
        k = 0
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            lighting[k] = line.split()[3] if len(line.split()) > 3 else "day"
            k += 1
    with torch.no_grad():
        for i in val_idx:
            x = torch.from_numpy(images[i].astype(np.float32).transpose(2, 0, 1)[None] / 255.0)
            pred = model(x).argmax(1)[0].numpy().astype(bool)
            ious[lighting.get(int(i), "day")].append(iou(pred, masks[i].astype(bool)))
    summary = {k: (float(np.mean(v)) if v else None) for k, v in ious.items()}
    print(f"validation ground IoU: day {summary['day']}, night {summary['night']}", flush=True)

    dummy = torch.zeros(1, 3, h, w)
    tmp = args.out + ".tmp"
    torch.onnx.export(model, dummy, tmp, opset_version=11, input_names=["image"], output_names=["logits"])
    os.replace(tmp, args.out)
    meta = {
        "model": os.path.basename(args.out),
        "architecture": f"U-Net, 3 levels, {'-'.join(map(str, channels))} channels, batch norm, nearest upsampling",
        "input": {"name": "image", "shape": [1, 3, h, w], "format": "RGB float32 in [0, 1]"},
        "output": {"name": "logits", "shape": [1, 2, h, w], "ground_class": 1},
        "command": " ".join(["/usr/bin/python3", "tools/train_segmenter/train.py"] + sys.argv[1:]),
        "seed": args.seed, "steps": args.steps, "batch": args.batch, "lr": args.lr,
        "training_frames": int(len(train_idx)), "training_world_seeds": [s for s in seeds if s not in val_seeds],
        "validation_world_seeds": sorted(val_seeds), "validation_ground_iou": summary,
        "train_seconds": round(time.time() - t0, 1), "torch": torch.__version__,
        "training_ground_fraction": float(ground_fraction),
    }
    render_metrics = os.path.join(args.data, "metrics.json")
    if os.path.exists(render_metrics):
        with open(render_metrics) as f:
            meta["data"] = json.load(f)  # how `tenax segment render` made the frames
    with open(os.path.splitext(args.out)[0] + ".json", "w") as f:
        json.dump(meta, f, indent=2)
    print(f"wrote {args.out} ({os.path.getsize(args.out) / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
