"""fonav's training tools: the energy-based U-Net (PELU output), its four losses, training on
`fonav dataset` output, and ONNX export with the metadata the Rust predictor validates."""
