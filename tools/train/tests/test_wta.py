"""MPC-WTA's network: the WTA loss by hand, the k_top schedule, and the ONNX export's metadata."""

import json
import math

import numpy as np
import onnxruntime as ort
import torch

from fonav_train import export, wta
from fonav_train.tensor import InputSpec


def test_the_wta_loss_by_hand():
    # B = 1, T = 1, M = 3 hypotheses at squared errors 1, 4 and 9 from the truth (0, 0).
    h = torch.tensor([[[[1.0, 0.0], [0.0, 2.0], [3.0, 0.0]]]])
    y = torch.zeros(1, 1, 2)
    assert wta.wta_loss(h, y, 1).item() == 1.0  # only the winner counts
    assert math.isclose(wta.wta_loss(h, y, 2).item(), 2.5, rel_tol=1e-6)  # evolving: the two best
    assert math.isclose(wta.wta_loss(h, y, 3).item(), 14 / 3, rel_tol=1e-6)
    # The winner is chosen per step: step 2's best is another hypothesis than step 1's.
    h2 = torch.tensor([[[[0.0, 0.0], [5.0, 0.0]], [[5.0, 0.0], [1.0, 0.0]]]])
    y2 = torch.tensor([[[0.0, 0.0], [1.0, 0.0]]])
    assert wta.wta_loss(h2, y2, 1).item() == 0.0


def test_only_the_winner_gets_a_gradient_under_plain_wta():
    h = torch.tensor([[[[1.0, 0.0], [3.0, 0.0]]]], requires_grad=True)
    wta.wta_loss(h, torch.zeros(1, 1, 2), 1).backward()
    assert h.grad[0, 0, 1].abs().sum() == 0.0
    assert h.grad[0, 0, 0, 0] == 2.0


def test_the_k_top_schedule_follows_the_authors_and_ends_in_plain_wta():
    assert wta.k_top_schedule(10) == [20, 10, 8, 7, 6, 5, 4, 3, 2, 1]
    s = wta.k_top_schedule(15)
    assert s[0] == 20 and s[-1] == 1 and s == sorted(s, reverse=True)
    assert wta.k_top_schedule(1) == [1]


def test_the_export_writes_the_graph_and_metadata_rust_reads(tmp_path):
    torch.manual_seed(0)
    spec = InputSpec(64, 0.2, 5)
    net = wta.WtaNet(spec.channels, 20)
    params = sum(p.numel() for p in net.parameters())
    assert params < 2_000_000 / 4  # the shipped file stays under 2 MB in fp32
    out = tmp_path / "m.onnx"
    export.export_hypotheses(net, spec, 20, 20, out, {"kind": "wta", "network": {"parameters": params}})
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["schema"] == "fonav-hypotheses-model/1"
    assert (meta["kind"], meta["horizon"], meta["hypotheses"], meta["history"]) == ("wta", 20, 20, 5)
    assert (meta["input_name"], meta["output_name"]) == ("input", "hypotheses")
    assert meta["channels"][-1] == "scene" and len(meta["channels"]) == 6
    assert meta["network"]["parameters"] == params
    x = np.random.default_rng(0).random((3, 6, 64, 64), dtype=np.float32)
    session = ort.InferenceSession(str(out), providers=["CPUExecutionProvider"])
    got = session.run(["hypotheses"], {"input": x})[0]
    assert got.shape == (3, 20, 20, 2)
    want = net.eval()(torch.from_numpy(x)).detach().numpy()
    assert np.abs(got - want).max() < 1e-4
