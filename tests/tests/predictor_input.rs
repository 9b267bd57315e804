//! One input definition, two implementations: the tensors `tools/train` (Python) builds for the
//! golden histories must equal services/predictor's `InputSpec` tensors to 1e-6.
//! Regenerate the golden file with `python -m fonav_train.golden` after changing either side.

use fonav_predictor::InputSpec;
use fonav_sim::Map;
use glam::DVec2;

#[test]
fn rust_and_python_input_tensors_agree_to_1e_6() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("predictor-input-golden.json")).unwrap(),
    )
    .unwrap();
    let bytes = std::fs::read(dir.join("predictor-input-golden.f32")).unwrap();
    let golden: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let cases = manifest["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    let mut at = 0;
    for (i, case) in cases.iter().enumerate() {
        let spec = InputSpec {
            crop_px: case["crop_px"].as_u64().unwrap() as usize,
            resolution: case["resolution_m_px"].as_f64().unwrap(),
            history: 5,
        };
        let map = Map::builtin(case["map"].as_str().unwrap())
            .unwrap()
            .geometry;
        let history: Vec<DVec2> = case["history"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| DVec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
            .collect();
        let mut rust = vec![0.0f32; spec.len()];
        spec.write(&map, &history, &mut rust).unwrap();
        let python = &golden[at..at + spec.len()];
        at += spec.len();
        let worst = rust
            .iter()
            .zip(python)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst <= 1e-6, "case {i}: largest difference {worst}");
        // The scene channel must have both free and occupied pixels where the case is built
        // to (near obstacles / over the boundary), or the comparison proves little.
        let hw = spec.crop_px * spec.crop_px;
        let occupied = rust[5 * hw..].iter().filter(|v| **v == 0.0).count();
        assert!(
            occupied > 0 && occupied < hw,
            "case {i}: scene all one value"
        );
    }
    assert_eq!(at, golden.len(), "golden file has values no case uses");
}
