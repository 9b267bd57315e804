"""Trains MPC-SGAN's generator (`sgan.py`) adversarially with the variety loss on `fonav dataset`
output and exports it to ONNX with the noise as an explicit input.

    python -m fonav_train.train_sgan --dataset runs/datasets/warehouse \
        --out services/predictor/models/warehouse-sgan --epochs 20 --seed 1

Adam (lr 1e-3) for both networks, batch 64, k = 20 samples per person in the variety loss (the
authors' best_k 20), L2 weight 1. Writes <out>.onnx, <out>.json and <out>.log.csv (per epoch:
losses, validation minADE/minFDE over 20 samples, m)."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

from . import data, export, sgan

SCHEMA = "fonav-sgan-model/1"


def parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="fonav_train.train_sgan", description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", type=Path, required=True)
    p.add_argument("--out", type=Path, required=True, help="output path without extension")
    p.add_argument("--samples", type=int, default=0, help="training samples (0: all)")
    p.add_argument("--validation", type=int, default=500)
    p.add_argument("--epochs", type=int, default=20)
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--best-k", type=int, default=sgan.SAMPLES)
    p.add_argument("--l2-weight", type=float, default=1.0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    return p.parse_args(argv)


@torch.no_grad()
def min_ade_fde(gen: sgan.Generator, obs: torch.Tensor, truth: torch.Tensor, k: int) -> tuple[float, float]:
    gen.eval()
    fake = gen(obs, torch.randn(len(obs), k, sgan.NOISE))
    err = ((fake - truth[:, None]) ** 2).sum(-1).sqrt()  # B × S × T
    return err.mean(-1).min(1).values.mean().item(), err[..., -1].min(1).values.mean().item()


def macs_per_person(steps: int, history: int, samples: int) -> int:
    """Multiply-adds of one person's `samples` futures (linear and LSTM-cell layers)."""
    lstm = 4 * sgan.HIDDEN * (sgan.EMBED + sgan.HIDDEN)
    encoder = (history - 1) * (2 * sgan.EMBED + lstm)
    context = sgan.HIDDEN * sgan.MLP + sgan.MLP * (sgan.HIDDEN - sgan.NOISE)
    decoder = steps * (2 * sgan.EMBED + lstm + sgan.HIDDEN * 2)
    return encoder + context + samples * decoder


def export_generator(gen: sgan.Generator, history: int, onnx_path: Path, metadata: dict) -> None:
    gen = gen.eval()
    dummy = (torch.zeros(2, history - 1, 2), torch.zeros(2, 3, sgan.NOISE))
    batch = torch.export.Dim("batch", min=1, max=1024)
    samples = torch.export.Dim("samples", min=1, max=1000)
    torch.onnx.export(
        gen, dummy, str(onnx_path),
        input_names=["displacements", "noise"], output_names=["offsets"], opset_version=export.OPSET,
        dynamic_shapes={"displacements": {0: batch}, "noise": {0: batch, 1: samples}},
        external_data=False, dynamo=True,
    )
    meta = {
        "schema": SCHEMA, "kind": "sgan", "history": history, "horizon": gen.steps, "tick_s": 0.2,
        "noise_dim": sgan.NOISE, "noise": "standard normal, one vector per person and sample",
        "input_names": ["displacements", "noise"], "output_name": "offsets",
        "output_units": "m, offset (east, north) from the current position",
        "opset": export.OPSET, "git_commit": export.git_commit(), **metadata,
    }
    onnx_path.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    s = data.read_samples(args.dataset)
    n = len(s) if args.samples <= 0 else min(args.samples + args.validation, len(s))
    chosen = rng.permutation(len(s))[:n]
    past = torch.from_numpy(s.past[chosen]).float()
    truth = torch.from_numpy(s.future[chosen] - s.past[chosen][:, -1:, :]).float()
    obs = sgan.displacements(past)
    n_val = min(args.validation, n // 10)
    o_tr, y_tr, o_va, y_va = obs[n_val:], truth[n_val:], obs[:n_val], truth[:n_val]
    print(f"train_sgan: {len(o_tr)} samples, {n_val} validation", flush=True)

    steps, history = truth.shape[1], past.shape[1]
    gen, disc = sgan.Generator(steps), sgan.Discriminator()
    opt_g = torch.optim.Adam(gen.parameters(), lr=1e-3)
    opt_d = torch.optim.Adam(disc.parameters(), lr=1e-3)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    log_path = args.out.with_suffix(".log.csv")
    log_path.write_text("epoch,d_loss,g_adv,g_l2,validation_min_ade_m,validation_min_fde_m,steps,seconds\n")
    n_steps, seconds = 0, 0.0
    for epoch in range(args.epochs):
        gen.train()
        t_epoch = time.time()
        perm = torch.randperm(len(o_tr))
        sums = np.zeros(3)
        batches = 0
        for b in range(0, len(perm), args.batch):
            idx = perm[b : b + args.batch]
            o, y = o_tr[idx], y_tr[idx]
            fake = gen(o, torch.randn(len(idx), args.best_k, sgan.NOISE))
            real_logit = disc(sgan.full_sequence(o, y))
            fake_logit = disc(sgan.full_sequence(o, fake[:, 0].detach()))
            d_loss = (F.binary_cross_entropy_with_logits(real_logit, torch.ones_like(real_logit))
                      + F.binary_cross_entropy_with_logits(fake_logit, torch.zeros_like(fake_logit)))
            opt_d.zero_grad()
            d_loss.backward()
            opt_d.step()
            g_logit = disc(sgan.full_sequence(o, fake[:, 0]))
            adv = F.binary_cross_entropy_with_logits(g_logit, torch.ones_like(g_logit))
            l2 = sgan.variety_loss(fake, y)
            g_loss = adv + args.l2_weight * l2
            if not torch.isfinite(g_loss):
                raise SystemExit(f"train_sgan: loss became {g_loss.item()} at epoch {epoch + 1}")
            opt_g.zero_grad()
            g_loss.backward()
            opt_g.step()
            sums += [d_loss.item(), adv.item(), l2.item()]
            batches += 1
            n_steps += 1
        seconds += time.time() - t_epoch
        ade, fde = min_ade_fde(gen, o_va, y_va, sgan.SAMPLES)
        d, a, l = sums / max(batches, 1)
        with open(log_path, "a") as f:
            f.write(f"{epoch + 1},{d:.5f},{a:.5f},{l:.5f},{ade:.4f},{fde:.4f},{n_steps},{seconds:.1f}\n")
        print(f"train_sgan: epoch {epoch + 1}/{args.epochs} D {d:.3f} G adv {a:.3f} l2 {l:.4f} "
              f"minADE {ade:.3f} minFDE {fde:.3f} m ({seconds:.0f} s)", flush=True)

    export_generator(gen, history, args.out.with_suffix(".onnx"), {
        "dataset": {"path": str(args.dataset), "scene": s.manifest["scene"], "seed": s.manifest.get("seed"),
                    "samples_used": len(o_tr)},
        "training": {"command": "python -m fonav_train.train_sgan " + shlex.join(argv), "epochs": args.epochs,
                     "best_k": args.best_k, "l2_weight": args.l2_weight, "steps": n_steps,
                     "seconds": round(seconds, 1), "seed": args.seed},
        "network": {"macs_per_person": macs_per_person(steps, history, sgan.SAMPLES),
                    "macs_per_person_samples": sgan.SAMPLES,
                    "parameters": sum(p.numel() for p in gen.parameters())},
    })
    print(f"train_sgan: wrote {args.out.with_suffix('.onnx')} after {n_steps} steps, {seconds:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
