//! The paper's published figures (RA-L 2025 Table I, Tables S3/S4 and the success-rate figure),
//! printed beside fonav's so a reader can compare without opening the PDF.

/// One published row: lin, ang, static, dyn, dev mean/std/max, solve mean/max (s), success %.
#[derive(Debug, Clone, Copy)]
pub struct PaperRow {
    /// Scenario name (`s1`…).
    pub scenario: &'static str,
    /// Method as the paper names it.
    pub method: &'static str,
    /// The ten Table I columns; `None` where the paper gives only the success rate.
    pub values: [Option<f64>; 10],
}

const fn full(scenario: &'static str, method: &'static str, v: [f64; 10]) -> PaperRow {
    PaperRow {
        scenario,
        method,
        values: [
            Some(v[0]),
            Some(v[1]),
            Some(v[2]),
            Some(v[3]),
            Some(v[4]),
            Some(v[5]),
            Some(v[6]),
            Some(v[7]),
            Some(v[8]),
            Some(v[9]),
        ],
    }
}

const fn success(scenario: &'static str, method: &'static str, pct: f64) -> PaperRow {
    PaperRow {
        scenario,
        method,
        values: [
            None,
            None,
            None,
            None,
            None,
            None,
            None,
            None,
            None,
            Some(pct),
        ],
    }
}

/// Every published row fonav can be compared against.
pub const ROWS: &[PaperRow] = &[
    full(
        "s1",
        "MPC-ENLL",
        [
            0.040, 0.048, 0.333, 0.704, 0.632, 0.375, 1.270, 0.008, 0.036, 96.0,
        ],
    ),
    full(
        "s1",
        "MPC-nCVM",
        [
            0.063, 0.092, 0.594, 0.337, 0.856, 1.395, 6.009, 0.012, 0.102, 8.0,
        ],
    ),
    full(
        "s1",
        "MPC-BCE",
        [
            0.048, 0.050, 0.218, 0.612, 0.498, 0.301, 0.990, 0.012, 0.103, 57.0,
        ],
    ),
    full(
        "s1",
        "MPC-KLD",
        [
            0.046, 0.054, 0.254, 0.515, 0.475, 0.289, 0.999, 0.010, 0.102, 43.0,
        ],
    ),
    full(
        "s1",
        "MPC-SGAN",
        [
            0.057, 0.062, 0.542, 0.341, 0.395, 0.243, 0.875, 0.012, 0.102, 11.0,
        ],
    ),
    full(
        "s1",
        "TEB-MPC",
        [
            0.015, 0.009, 0.728, 0.312, 0.198, 0.109, 0.394, 0.005, 0.102, 5.0,
        ],
    ),
    success("s1", "RPP", 0.0),
    full(
        "s2",
        "MPC-ENLL",
        [
            0.040, 0.024, 0.492, 0.927, 0.210, 0.109, 0.479, 0.010, 0.103, 91.0,
        ],
    ),
    full(
        "s2",
        "MPC-nCVM",
        [
            0.046, 0.031, 0.475, 0.730, 0.229, 0.115, 0.500, 0.011, 0.103, 84.0,
        ],
    ),
    full(
        "s2",
        "MPC-BCE",
        [
            0.049, 0.048, 0.303, 1.601, 0.391, 0.149, 0.859, 0.010, 0.103, 89.0,
        ],
    ),
    full(
        "s2",
        "MPC-KLD",
        [
            0.058, 0.050, 0.366, 1.094, 0.343, 0.125, 0.574, 0.011, 0.103, 75.0,
        ],
    ),
    full(
        "s2",
        "MPC-SGAN",
        [
            0.031, 0.019, 0.472, 0.553, 0.243, 0.269, 2.893, 0.007, 0.102, 63.0,
        ],
    ),
    full(
        "s2",
        "TEB-MPC",
        [
            0.010, 0.012, 0.395, 0.474, 0.206, 0.111, 0.453, 0.005, 0.102, 56.0,
        ],
    ),
    full(
        "s2",
        "RPP",
        [
            0.027, 0.000, 0.500, 0.393, 0.191, 0.109, 0.300, 0.000, 0.001, 16.0,
        ],
    ),
    full(
        "s3",
        "MPC-ENLL",
        [
            0.027, 0.048, 0.733, 0.898, 1.262, 0.941, 2.201, 0.013, 0.103, 77.0,
        ],
    ),
    // MPC-WTA: the paper copies these from the authors' RA-L 2023 (ze_2023).
    success("s1", "MPC-WTA", 94.0),
    success("s2", "MPC-WTA", 81.0),
    success("s3", "MPC-nCVM", 5.0),
    success("s3", "MPC-SGAN", 11.0),
    success("s3", "TEB-MPC", 6.0),
    success("s3", "RPP", 0.0),
    success("s4", "MPC-ENLL", 90.0),
    success("s4", "MPC-BCE", 19.0),
    success("s4", "MPC-KLD", 18.0),
];

/// The paper's method name for a controller/predictor pair.
pub fn method_name(controller: &str, predictor: &str) -> String {
    match (controller, predictor) {
        ("rpp", _) => "RPP".into(),
        ("mpc", "ncvm") => "MPC-nCVM".into(),
        ("dwa", _) => "DWA-CVM".into(),
        ("teb-mpc", _) => "TEB-MPC".into(),
        (c, p) => format!("{}-{}", c.to_uppercase(), p.to_uppercase()),
    }
}

/// The published row for a scenario and method, if there is one.
pub fn lookup(scenario: &str, method: &str) -> Option<&'static PaperRow> {
    ROWS.iter()
        .find(|r| r.scenario == scenario && r.method == method)
}
