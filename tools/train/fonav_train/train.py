"""Trains one predictor on `fonav dataset` output and exports it to ONNX.

    python -m fonav_train.train --dataset runs/datasets/warehouse --loss enll \
        --out services/predictor/models/warehouse-enll --samples 6000 --epochs 10 --seed 1

Adam (lr 1e-3, weight decay 1e-4, betas 0.99/0.999), ExponentialLR 0.99 per epoch, batch 20
(reference §6.5). It checkpoints every epoch next to the output and resumes from there, so a
stopped run loses at most one epoch. Writes <out>.onnx, <out>.json (metadata) and <out>.log.csv
(loss per epoch)."""

from __future__ import annotations

import argparse
import csv
import shlex
import sys
import time
from pathlib import Path

import numpy as np
import torch

from . import data, distill, export, losses
from .model import UNet, macs_per_person
from .tensor import InputSpec


def parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="fonav_train.train", description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", type=Path, required=True, help="a `fonav dataset` output directory")
    p.add_argument("--loss", choices=losses.LOSSES, required=True)
    p.add_argument("--out", type=Path, required=True, help="output path without extension")
    p.add_argument("--samples", type=int, default=6000, help="training samples drawn from the dataset")
    p.add_argument("--validation", type=int, default=300, help="held-out samples for the validation loss")
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--max-steps", type=int, default=0, help="stop after this many optimiser steps (0: no limit)")
    p.add_argument("--batch", type=int, default=20)
    p.add_argument("--crop-px", type=int, default=64)
    p.add_argument("--resolution", type=float, default=0.2, help="metres per pixel")
    p.add_argument("--width", type=int, default=16, help="channels of the first block (16: the authors' network)")
    p.add_argument("--teacher", type=Path, help="an exported ENLL model whose maps the student also learns (distillation)")
    p.add_argument("--distill-weight", type=float, default=1.0, help="weight of KL(teacher ‖ student) beside the ENLL")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    spec = InputSpec(args.crop_px, args.resolution, 5)
    sigma_px = losses.SIGMA_M / args.resolution

    samples = data.read_samples(args.dataset)
    n = min(args.samples + args.validation, len(samples))
    chosen = rng.permutation(len(samples))[:n]
    n_val = min(args.validation, n // 10)
    t0 = time.time()
    x, y = data.build(samples, spec, chosen)
    x_tr, y_tr = torch.from_numpy(x[n_val:]), torch.from_numpy(y[n_val:])
    x_va, y_va = torch.from_numpy(x[:n_val]), torch.from_numpy(y[:n_val])
    print(f"train: {len(x_tr)} samples, {n_val} validation, tensors in {time.time() - t0:.1f} s", flush=True)
    p_teacher = None
    if args.teacher is not None:
        if args.loss != "enll":
            raise SystemExit("train: --teacher distils an ENLL teacher into an ENLL student; use --loss enll")
        t0 = time.time()
        p_teacher = torch.from_numpy(distill.teacher_probabilities(args.teacher, x[n_val:], args.threads))
        print(f"train: teacher maps from {args.teacher} in {time.time() - t0:.1f} s", flush=True)

    model = UNet(spec.channels, y.shape[1], losses.output_layer_for(args.loss), args.width)
    model = model.to(memory_format=torch.channels_last)
    opt = torch.optim.Adam(model.parameters(), lr=1e-3, weight_decay=1e-4, betas=(0.99, 0.999))
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=0.99)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    ckpt_path = args.out.with_suffix(".ckpt")
    log_path = args.out.with_suffix(".log.csv")
    start_epoch, steps, seconds = 0, 0, 0.0
    if ckpt_path.exists():
        ckpt = torch.load(ckpt_path, weights_only=False)
        if same_run(ckpt["argv"], argv):
            model.load_state_dict(ckpt["model"])
            opt.load_state_dict(ckpt["opt"])
            sched.load_state_dict(ckpt["sched"])
            torch.set_rng_state(ckpt["torch_rng"])
            start_epoch, steps, seconds = ckpt["epoch"], ckpt["steps"], ckpt["seconds"]
            print(f"train: resuming after epoch {start_epoch}", flush=True)
    if start_epoch == 0:
        log_path.write_text("epoch,train_loss,validation_loss,steps,seconds\n")

    for epoch in range(start_epoch, args.epochs):
        if args.max_steps and steps >= args.max_steps:
            break
        model.train()
        t_epoch = time.time()
        perm = torch.randperm(len(x_tr))
        total, count = 0.0, 0
        for b in range(0, len(perm), args.batch):
            idx = perm[b : b + args.batch]
            out = model(x_tr[idx].contiguous(memory_format=torch.channels_last))
            l = losses.loss(args.loss, out, y_tr[idx], sigma_px)
            if p_teacher is not None:
                l = l + args.distill_weight * distill.kd_loss(out, p_teacher[idx])
            if not torch.isfinite(l):
                raise SystemExit(f"train: loss became {l.item()} at epoch {epoch + 1}, step {steps}")
            opt.zero_grad()
            l.backward()
            opt.step()
            total += l.item() * len(idx)
            count += len(idx)
            steps += 1
            if args.max_steps and steps >= args.max_steps:
                break
        sched.step()
        seconds += time.time() - t_epoch
        val = validate(model, args.loss, x_va, y_va, sigma_px)
        with open(log_path, "a") as f:
            f.write(f"{epoch + 1},{total / max(count, 1):.6f},{val:.6f},{steps},{seconds:.1f}\n")
        print(f"train: epoch {epoch + 1}/{args.epochs} loss {total / max(count, 1):.4f} val {val:.4f} ({seconds:.0f} s)", flush=True)
        torch.save(
            {"argv": argv, "model": model.state_dict(), "opt": opt.state_dict(), "sched": sched.state_dict(),
             "torch_rng": torch.get_rng_state(), "epoch": epoch + 1, "steps": steps, "seconds": seconds},
            ckpt_path,
        )

    export.export(
        model.to(memory_format=torch.contiguous_format), spec, y.shape[1], args.out.with_suffix(".onnx"),
        {
            "loss": args.loss,
            "output_layer": losses.output_layer_for(args.loss),
            "dataset": {"path": str(args.dataset), "scene": samples.manifest["scene"],
                        "seed": samples.manifest.get("seed"), "samples_used": len(x_tr)},
            "training": {"command": "python -m fonav_train.train " + shlex.join(argv), "epochs": args.epochs,
                         "steps": steps, "seconds": round(seconds, 1), "seed": args.seed, "sigma_px": sigma_px},
            "network": {"width": args.width, "macs_per_person": macs_per_person(model, spec.channels, spec.crop_px),
                        "parameters": sum(p.numel() for p in model.parameters())},
            **({"distillation": {"teacher": str(args.teacher), "weight": args.distill_weight}} if args.teacher else {}),
        },
    )
    print(f"train: wrote {args.out.with_suffix('.onnx')} after {steps} steps, {seconds:.0f} s", flush=True)
    return 0


def same_run(a: list[str], b: list[str]) -> bool:
    """True when two command lines differ at most in --epochs (so a run can be extended or cut
    short and still resume)."""

    def strip(argv: list[str]) -> list[str]:
        out, skip = [], False
        for x in argv:
            if skip:
                skip = False
            elif x == "--epochs":
                skip = True
            elif not x.startswith("--epochs="):
                out.append(x)
        return out

    return strip(a) == strip(b)


@torch.no_grad()
def validate(model: UNet, kind: str, x: torch.Tensor, y: torch.Tensor, sigma_px: float) -> float:
    if len(x) == 0:
        return float("nan")
    model.eval()
    total = 0.0
    for b in range(0, len(x), 50):
        total += losses.loss(kind, model(x[b : b + 50]), y[b : b + 50], sigma_px).item() * len(x[b : b + 50])
    return total / len(x)


if __name__ == "__main__":
    raise SystemExit(main())
