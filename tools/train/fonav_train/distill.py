"""Knowledge distillation: the teacher's probability maps as a second target for a smaller
student. The teacher (an exported ENLL model) runs once over the training inputs in ONNX
Runtime; its maps are kept in float16 (6000 samples × 20 × 64 × 64 is 1 GB)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch


def teacher_probabilities(onnx_path: Path, x: np.ndarray, threads: int, batch: int = 50) -> np.ndarray:
    """p_T = E'_T / ΣE'_T per step for every input: n × T × H × W, float16."""
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = threads
    so.inter_op_num_threads = 1
    session = ort.InferenceSession(str(onnx_path), so, providers=["CPUExecutionProvider"])
    name = session.get_inputs()[0].name
    out = None
    for b in range(0, len(x), batch):
        e = session.run(None, {name: x[b : b + batch]})[0].astype(np.float64)
        if not np.all(np.isfinite(e)) or e.min() <= 0:
            raise SystemExit(f"distill: {onnx_path}: the teacher's output is not a positive energy (an ENLL model?)")
        p = e / e.sum(axis=(2, 3), keepdims=True)
        if out is None:
            out = np.empty((len(x), *p.shape[1:]), dtype=np.float16)
        out[b : b + batch] = p
    return out


def kd_loss(out: torch.Tensor, p_teacher: torch.Tensor) -> torch.Tensor:
    """KL(p_T ‖ p_S) summed over steps, batch mean, with p_S = E'_S / ΣE'_S (the ENLL's own
    normalisation, so the term is scale-free like the ENLL)."""
    b, t, h, w = out.shape
    e = out.reshape(b, t, h * w)
    log_ps = torch.log(e) - torch.log(e.sum(-1, keepdim=True))
    pt = p_teacher.reshape(b, t, h * w).float()
    kl = (pt * (torch.log(pt.clamp_min(1e-12)) - log_ps)).sum(-1)
    return kl.sum(-1).mean()
