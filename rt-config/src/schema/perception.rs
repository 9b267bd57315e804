//! `[cgf]` and `[predictor]`: prediction of pedestrians and its clustering.

use fonav_shared_types::units::Metres;
use serde::{Deserialize, Serialize};

/// `[cgf]`: clustering of predicted positions into Gaussian ellipses.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CgfConfig {
    /// DBSCAN neighbourhood radius in metres, > 0.
    pub eps_m: Metres,
    /// DBSCAN minimum samples per cluster, >= 1.
    pub min_samples: usize,
    /// Ellipse semi-axes are `k_sigma` standard deviations (dimensionless), > 0.
    pub k_sigma: f64,
    /// Most ellipses per time step, 1..=64.
    pub max_ellipses: usize,
    /// Shape of the fitted covariance.
    pub covariance: CovarianceModel,
    /// How samples of several people are clustered.
    pub grouping: CgfGrouping,
}

/// Shape of the covariance fitted to each cluster.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CovarianceModel {
    /// Full 2×2 covariance: rotated ellipses (`"full"`).
    Full,
    /// Diagonal covariance: axis-aligned ellipses (`"axis-aligned"`).
    AxisAligned,
}

/// How the predicted samples of several people are grouped before clustering.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CgfGrouping {
    /// All people's samples are clustered together (`"pooled"`).
    Pooled,
    /// Each person's samples are clustered separately (`"per-person"`).
    PerPerson,
}

/// `[predictor]`: the learned / NCVM trajectory predictor.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PredictorConfig {
    /// Side of the map crop in pixels, a multiple of 16 in 16..=512.
    pub crop_px: usize,
    /// Map resolution in metres per pixel, (0, 1].
    pub resolution_m_px: f64,
    /// Past positions fed to the predictor, 2..=20.
    pub history: usize,
    /// Samples drawn from each predicted probability map, 1..=10000.
    pub samples_per_map: usize,
    /// Samples of the noisy constant-velocity model (NCVM), 1..=1000.
    pub ncvm_samples: usize,
    /// Heading noise of the NCVM in degrees, [0, 90].
    pub ncvm_sigma_deg: f64,
    /// Futures MPC-SGAN's generator draws per person and tick (one seeded noise vector each;
    /// the authors draw 20), 1..=1000.
    pub sgan_samples: usize,
    /// What the network sees.
    pub input: PredictorInput,
    /// Map cells below this fraction of the maximum are ignored, [0, 1).
    pub threshold_ratio: f64,
    /// A person slower than this over the whole history is predicted to stay where they are
    /// by the learned predictor (its training data has no standing people), m/s, [0, 1].
    pub standing_speed_m_s: f64,
    /// Threads used inside one inference, 1..=64.
    pub intra_threads: usize,
    /// Busy-wait instead of sleeping between requests.
    pub spinning: bool,
    /// Which shipped network runs when no model file is named.
    pub network: PredictorNetwork,
    /// Use the static int8 (QDQ) variant of the shipped teacher (`<map>-<loss>-int8.onnx`).
    pub quantized: bool,
}

/// Which of the shipped networks the learned predictor runs.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum PredictorNetwork {
    /// The distilled student, `<map>-<loss>-student.onnx`: a quarter of the teacher's
    /// multiply-adds; the teacher where no student is shipped (`"student"`).
    Student,
    /// The authors' network, `<map>-<loss>.onnx` (`"teacher"`).
    Teacher,
}

/// What the predictor network sees.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum PredictorInput {
    /// A crop of `crop_px` around each person (`"crop"`).
    Crop,
    /// The whole map (`"full-map"`).
    FullMap,
}
