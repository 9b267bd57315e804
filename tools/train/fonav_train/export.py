"""ONNX export (opset 18, dynamic batch, weights inside the file) and the metadata JSON that the
Rust predictor validates on load."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import torch

from .model import UNet
from .tensor import InputSpec

OPSET = 18
INPUT_NAME = "input"
OUTPUT_NAME = "energy"
SCHEMA = "fonav-predictor-model/1"


def git_commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True, cwd=Path(__file__).parent
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _export_crop_model(model: torch.nn.Module, spec: InputSpec, output_name: str, onnx_path: Path) -> None:
    """ONNX export of a network that reads the U-Net's input crop, with a dynamic batch."""
    model = model.eval()
    dummy = torch.zeros(2, spec.channels, spec.crop_px, spec.crop_px)
    batch = torch.export.Dim("batch", min=1, max=1024)
    torch.onnx.export(
        model,
        (dummy,),
        str(onnx_path),
        input_names=[INPUT_NAME],
        output_names=[output_name],
        opset_version=OPSET,
        dynamic_shapes={"x": {0: batch}},
        external_data=False,
        dynamo=True,
    )


def _crop_metadata(spec: InputSpec, steps: int) -> dict:
    """The crop and history fields every crop model's metadata starts with, in this order."""
    return {
        "crop_px": spec.crop_px,
        "resolution_m_px": spec.resolution,
        "history": spec.history,
        "horizon": steps,
    }


def _channels(spec: InputSpec) -> list[str]:
    return [f"distance_p{i}" for i in range(spec.history)] + ["scene"]


def export(model: UNet, spec: InputSpec, steps: int, onnx_path: Path, metadata: dict) -> None:
    _export_crop_model(model, spec, OUTPUT_NAME, onnx_path)
    meta = {
        "schema": SCHEMA,
        **_crop_metadata(spec, steps),
        "channels": _channels(spec),
        "input_name": INPUT_NAME,
        "output_name": OUTPUT_NAME,
        "opset": OPSET,
        "git_commit": git_commit(),
        **metadata,
    }
    onnx_path.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")


HYPOTHESES_SCHEMA = "fonav-hypotheses-model/1"
HYPOTHESES_OUTPUT = "hypotheses"


def export_hypotheses(model: torch.nn.Module, spec: InputSpec, steps: int, hypotheses: int, onnx_path: Path,
                      metadata: dict) -> None:
    """A multi-hypothesis predictor (MPC-WTA's): the U-Net's input crop in, `hypotheses`
    world-metre offsets from the current position per step out (batch × steps × M × 2)."""
    _export_crop_model(model, spec, HYPOTHESES_OUTPUT, onnx_path)
    meta = {
        "schema": HYPOTHESES_SCHEMA,
        **_crop_metadata(spec, steps),
        "hypotheses": hypotheses,
        "channels": _channels(spec),
        "input_name": INPUT_NAME,
        "output_name": HYPOTHESES_OUTPUT,
        "output_units": "m, offset (east, north) from the current position",
        "opset": OPSET,
        "git_commit": git_commit(),
        **metadata,
    }
    onnx_path.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")
