"""MPC-SGAN's generator: the variety loss by hand, shapes, and the ONNX export with its noise input."""

import json
import math

import numpy as np
import onnxruntime as ort
import torch

from fonav_train import sgan, train_sgan


def test_the_variety_loss_counts_only_the_closest_sample():
    truth = torch.zeros(1, 2, 2)  # B = 1, T = 2
    # Sample 0 is 1 m off at both steps (mean squared error 1); sample 1 is 3 m off (9).
    offsets = torch.tensor([[[[1.0, 0.0], [0.0, 1.0]], [[3.0, 0.0], [0.0, 3.0]]]])
    assert sgan.variety_loss(offsets, truth).item() == 1.0
    assert math.isclose(sgan.variety_loss(offsets[:, 1:], truth).item(), 9.0)


def test_the_generator_gives_cumulative_offsets_and_depends_on_the_noise():
    torch.manual_seed(0)
    g = sgan.Generator(20).eval()
    # The authors' sizes: embedding 16, hidden 32, MLP 64, noise 8 (no pooling, one layer).
    assert sum(p.numel() for p in g.parameters()) == 16_634
    obs = torch.full((2, 4, 2), 0.2)
    out = g(obs, torch.randn(2, 5, sgan.NOISE))
    assert out.shape == (2, 5, 20, 2)
    assert not torch.equal(out[0, 0], out[0, 1])
    seq = sgan.full_sequence(obs, out[:, 0])
    assert seq.shape == (2, 24, 2)
    assert torch.allclose(seq[:, 4:].cumsum(1), out[:, 0], atol=1e-6)


def test_the_export_takes_the_noise_as_an_input_and_writes_metadata(tmp_path):
    torch.manual_seed(0)
    g = sgan.Generator(20)
    out = tmp_path / "g.onnx"
    train_sgan.export_generator(g, 5, out, {"network": {"parameters": 16_634}})
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["schema"] == "fonav-sgan-model/1"
    assert (meta["kind"], meta["history"], meta["horizon"], meta["noise_dim"]) == ("sgan", 5, 20, 8)
    assert meta["input_names"] == ["displacements", "noise"] and meta["output_name"] == "offsets"
    session = ort.InferenceSession(str(out), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    x = (rng.standard_normal((3, 4, 2)) * 0.2).astype(np.float32)
    z = rng.standard_normal((3, 7, 8)).astype(np.float32)
    got = session.run(["offsets"], {"displacements": x, "noise": z})[0]
    assert got.shape == (3, 7, 20, 2)  # the sample count is the noise's, chosen at run time
    want = g.eval()(torch.from_numpy(x), torch.from_numpy(z)).detach().numpy()
    assert np.abs(got - want).max() < 1e-4


def test_multiply_adds_by_hand():
    # One LSTM cell step: 4 gates × 32 × (16 + 32) = 6144.
    assert train_sgan.macs_per_person(1, 2, 1) == (32 + 6144) + (32 * 64 + 64 * 24) + (32 + 6144 + 64)
