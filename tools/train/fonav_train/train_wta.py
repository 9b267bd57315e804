"""Trains MPC-WTA's multi-hypothesis network (`wta.py`) on `fonav dataset` output and exports it.

    python -m fonav_train.train_wta --dataset runs/datasets/warehouse \
        --out services/predictor/models/warehouse-wta --samples 6000 --epochs 10 --seed 1

The authors' optimiser (Adam lr 1e-3, weight decay 1e-4, betas 0.99/0.999, ExponentialLR 0.99
per epoch, batch 20) and evolving-WTA schedule (`wta.k_top_schedule`). Writes <out>.onnx,
<out>.json (metadata) and <out>.log.csv (loss per epoch; the validation column is the plain WTA
loss, k = 1, in m², and the mean over steps of the best hypothesis's error, m)."""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

import numpy as np
import torch

from . import data, export, wta
from .model import macs_per_person
from .tensor import InputSpec


def parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="fonav_train.train_wta", description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", type=Path, required=True, help="a `fonav dataset` output directory")
    p.add_argument("--out", type=Path, required=True, help="output path without extension")
    p.add_argument("--samples", type=int, default=6000, help="training samples drawn from the dataset")
    p.add_argument("--validation", type=int, default=300, help="held-out samples")
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--batch", type=int, default=20)
    p.add_argument("--hypotheses", type=int, default=wta.HYPOTHESES)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    return p.parse_args(argv)


def offsets(samples: data.Samples, index: np.ndarray) -> np.ndarray:
    """Futures as world-metre offsets from the current position (n × T × 2)."""
    return (samples.future[index] - samples.past[index][:, -1:, :]).astype(np.float32)


@torch.no_grad()
def validate(model: wta.WtaNet, x: torch.Tensor, y: torch.Tensor) -> tuple[float, float]:
    """Plain WTA loss (m²) and the best hypothesis's mean error per step (m)."""
    if len(x) == 0:
        return float("nan"), float("nan")
    model.eval()
    h = torch.cat([model(x[b : b + 50]) for b in range(0, len(x), 50)])
    err = ((h - y[:, :, None, :]) ** 2).sum(-1).min(-1).values
    return err.mean().item(), err.sqrt().mean().item()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    spec = InputSpec(64, 0.2, 5)

    samples = data.read_samples(args.dataset)
    n = min(args.samples + args.validation, len(samples))
    chosen = rng.permutation(len(samples))[:n]
    n_val = min(args.validation, n // 10)
    t0 = time.time()
    x, _ = data.build(samples, spec, chosen)
    y = offsets(samples, chosen)
    x_tr, y_tr = torch.from_numpy(x[n_val:]), torch.from_numpy(y[n_val:])
    x_va, y_va = torch.from_numpy(x[:n_val]), torch.from_numpy(y[:n_val])
    print(f"train_wta: {len(x_tr)} samples, {n_val} validation, tensors in {time.time() - t0:.1f} s", flush=True)

    steps = y.shape[1]
    model = wta.WtaNet(spec.channels, steps, args.hypotheses, spec.crop_px)
    opt = torch.optim.Adam(model.parameters(), lr=1e-3, weight_decay=1e-4, betas=(0.99, 0.999))
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=0.99)
    schedule = wta.k_top_schedule(args.epochs, args.hypotheses)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    log_path = args.out.with_suffix(".log.csv")
    log_path.write_text("epoch,k_top,train_loss,validation_wta_m2,validation_best_error_m,steps,seconds\n")
    n_steps, seconds = 0, 0.0
    for epoch, k_top in enumerate(schedule):
        model.train()
        t_epoch = time.time()
        perm = torch.randperm(len(x_tr))
        total, count = 0.0, 0
        for b in range(0, len(perm), args.batch):
            idx = perm[b : b + args.batch]
            loss = wta.wta_loss(model(x_tr[idx]), y_tr[idx], k_top)
            if not torch.isfinite(loss):
                raise SystemExit(f"train_wta: loss became {loss.item()} at epoch {epoch + 1}, step {n_steps}")
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
            count += len(idx)
            n_steps += 1
        sched.step()
        seconds += time.time() - t_epoch
        val, best = validate(model, x_va, y_va)
        with open(log_path, "a") as f:
            f.write(f"{epoch + 1},{k_top},{total / max(count, 1):.6f},{val:.6f},{best:.4f},{n_steps},{seconds:.1f}\n")
        print(f"train_wta: epoch {epoch + 1}/{args.epochs} k {k_top} loss {total / max(count, 1):.4f} "
              f"val {val:.4f} m² best {best:.3f} m ({seconds:.0f} s)", flush=True)

    macs = macs_per_person(model, spec.channels, spec.crop_px) + wta.linear_macs(model)
    export.export_hypotheses(
        model, spec, steps, args.hypotheses, args.out.with_suffix(".onnx"),
        {
            "kind": "wta",
            "dataset": {"path": str(args.dataset), "scene": samples.manifest["scene"],
                        "seed": samples.manifest.get("seed"), "samples_used": len(x_tr)},
            "training": {"command": "python -m fonav_train.train_wta " + shlex.join(argv), "epochs": args.epochs,
                         "k_top": schedule, "steps": n_steps, "seconds": round(seconds, 1), "seed": args.seed},
            "network": {"macs_per_person": macs, "parameters": sum(p.numel() for p in model.parameters())},
        },
    )
    print(f"train_wta: wrote {args.out.with_suffix('.onnx')} after {n_steps} steps, {seconds:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
