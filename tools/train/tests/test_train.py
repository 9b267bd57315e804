"""fonav_train: network shape and size, the losses on hand-checkable inputs, the golden file."""

import math
import subprocess
import sys
from pathlib import Path

import torch

from fonav_train import distill, losses
from fonav_train.model import UNet, macs_per_person


def test_unet_has_the_authors_parameter_count_and_shapes():
    net = UNet(6, 20, "pelu")
    # Reference §6.1: 1,079,136 conv + 2,208 BN affine + 340 output conv.
    assert sum(p.numel() for p in net.parameters()) == 1_081_684
    out = net.eval()(torch.randn(3, 6, 64, 64))
    assert out.shape == (3, 20, 64, 64)
    assert out.min() > 1e-6  # PELU = ELU + 1 + 1e-6 > 0


def test_the_mask_is_a_unit_peak_gaussian_floored_at_a_tenth():
    labels = torch.tensor([[[2.5, 1.5]]])  # centre of pixel (col 2, row 1)
    m = losses.gaussian_mask(labels, 3, 5, 1.0, True)[0, 0]
    assert m[1, 2] == 1.0
    assert math.isclose(m[1, 3].item(), math.exp(-0.5), rel_tol=1e-6)
    # Two pixels away: exp(−2) = 0.135 stays; (dx, dy) = (2, 1): exp(−2.5) = 0.082 < 0.1 → 0.
    assert math.isclose(m[1, 4].item(), math.exp(-2), rel_tol=1e-6)
    assert m[0, 4] == 0.0
    a = losses.gaussian_mask(labels, 3, 5, 1.0, False)[0, 0]
    assert math.isclose(a[1, 2].item(), 1 / (2 * math.pi), rel_tol=1e-6)


def test_losses_by_hand_on_flat_outputs():
    labels = torch.tensor([[[2.5, 1.5], [0.5, 0.5]]])  # B=1, T=2
    h, w = 3, 5
    mbar = losses.gaussian_mask(labels, h, w, 1.0, True)
    flat = torch.full((1, 2, h, w), 3.0)
    # ENLL of a flat E' is Σ_T ln(HW / ΣĀ): the scale of E' cancels.
    want = sum(math.log(h * w / mbar[0, t].sum().item()) for t in range(2))
    assert math.isclose(losses.loss("enll", flat, labels, 1.0).item(), want, rel_tol=1e-5)
    # NLL of a flat E is the same number (logsumexp of a constant).
    assert math.isclose(losses.loss("nll", flat, labels, 1.0).item(), want, rel_tol=1e-5)
    # BCE of zero logits is ln 2 whatever the target.
    zero = torch.zeros(1, 2, h, w)
    assert math.isclose(losses.loss("bce", zero, labels, 1.0).item(), math.log(2), rel_tol=1e-6)
    # KLD of zero energy: Σ_T ΣA · ln(HW).
    a = losses.gaussian_mask(labels, h, w, 1.0, False)
    want = sum(a[0, t].sum().item() * math.log(h * w) for t in range(2))
    assert math.isclose(losses.loss("kld", zero, labels, 1.0).item(), want, rel_tol=1e-5)


def test_a_peaked_enll_output_scores_better_than_a_flat_one():
    labels = torch.tensor([[[2.5, 1.5]]])
    flat = torch.ones(1, 1, 3, 5)
    peaked = flat.clone()
    peaked[0, 0, 1, 2] = 50.0
    assert losses.loss("enll", peaked, labels, 1.0) < losses.loss("enll", flat, labels, 1.0)


def test_the_committed_golden_file_is_what_this_code_builds():
    root = Path(__file__).resolve().parents[1]
    r = subprocess.run([sys.executable, "-m", "fonav_train.golden", "--check"], cwd=root, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_multiply_adds_are_counted_per_output_pixel():
    net = torch.nn.Sequential(torch.nn.Conv2d(3, 4, 3, padding=1), torch.nn.Conv2d(4, 2, 1))
    # 5×5 outputs: 3×3×3 inputs for each of 4 channels, then 4 inputs for each of 2 channels.
    assert macs_per_person(net, 3, 5) == 25 * 27 * 4 + 25 * 4 * 2
    teacher, student = UNet(6, 20, "pelu"), UNet(6, 20, "pelu", 8)
    ratio = macs_per_person(student, 6, 64) / macs_per_person(teacher, 6, 64)
    assert 0.25 < ratio < 0.27  # conv cost ∝ c_in·c_out; the 6 inputs and 20 outputs stay
    assert student.eval()(torch.randn(1, 6, 64, 64)).shape == (1, 20, 64, 64)


def test_the_distillation_term_is_the_kl_divergence_of_the_normalised_maps():
    teacher = torch.tensor([[[[1.0, 0.0]]]])  # B=1, T=1, 1×2 map: all mass on the left
    even = torch.tensor([[[[5.0, 5.0]]]])
    assert math.isclose(distill.kd_loss(even, teacher).item(), math.log(2), rel_tol=1e-6)
    # The student's scale cancels, as in the ENLL: E' = 3·p_T is a perfect student.
    same = torch.tensor([[[[0.25, 0.75]]]])
    assert abs(distill.kd_loss(3 * same, same).item()) < 1e-6


def test_compact_stores_weights_as_float16_and_outputs_barely_move(tmp_path):
    import json

    import numpy as np
    import onnx
    import onnxruntime as ort

    from fonav_train import compact

    # One 3×3 conv, 16 → 16 channels: 2304 weights (float16 after), 16 biases (too few: kept).
    conv = torch.nn.Conv2d(16, 16, 3, padding=1)
    path = tmp_path / "m.onnx"
    torch.onnx.export(conv, torch.randn(1, 16, 8, 8), str(path), input_names=["input"], dynamo=False)
    path.with_suffix(".json").write_text(json.dumps({"loss": "enll"}))
    before = path.stat().st_size
    x = np.random.default_rng(2).random((1, 16, 8, 8), dtype=np.float32)
    want = ort.InferenceSession(str(path)).run(None, {"input": x})[0]
    subprocess.run([sys.executable, "-m", "fonav_train.compact", str(path)], check=True, cwd=Path(__file__).parents[1])
    dtypes = {i.name: i.data_type for i in onnx.load(path).graph.initializer}
    assert sorted(dtypes.values()) == [onnx.TensorProto.FLOAT, onnx.TensorProto.FLOAT16]
    # 2304 weights × 2 bytes saved, give or take the Cast node's few bytes.
    assert abs((before - path.stat().st_size) - 2304 * 2) < 200
    got = ort.InferenceSession(str(path)).run(None, {"input": x})[0]
    assert np.max(np.abs(got - want)) <= 1e-3 * np.max(np.abs(want))
    assert json.loads(path.with_suffix(".json").read_text())["weights"] == "float16"
    # A second pass leaves the model as it is.
    size = path.stat().st_size
    subprocess.run([sys.executable, "-m", "fonav_train.compact", str(path)], check=True, cwd=Path(__file__).parents[1])
    assert path.stat().st_size == size


def test_every_shipped_model_together_stays_under_50_mb():
    models = Path(__file__).parents[3] / "services" / "predictor" / "models"
    total = sum(p.stat().st_size for p in models.rglob("*.onnx"))
    assert 0 < total < 50_000_000, f"{total} B of ONNX under {models}"
