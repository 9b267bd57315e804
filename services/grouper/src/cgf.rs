//! The CGF grouper: per horizon step, cluster the predicted samples and fit weighted ellipses.

use fonav_rt_config::{CgfConfig, CgfGrouping, CovarianceModel};
use fonav_shared_types::{Ellipse, Grouper, ObstacleForecast, Prediction, Track};
use glam::DVec2;

use crate::dbscan::{Dbscan, NOISE};
use crate::fit::{Moments, accumulate};

/// Clustering and Gaussian fitting (CGF, reference §7) behind the [`Grouper`] trait.
///
/// For each horizon step k = 1..=N (N = the longest per-person step count in the prediction):
///
/// 1. **Grouping.** [`CgfGrouping::Pooled`] clusters the samples of all people together (the
///    authors' default); [`CgfGrouping::PerPerson`] clusters each person alone (the paper's
///    "individual" comparison), so people closer than `eps` stay apart.
/// 2. **DBSCAN** (`eps`, `min_samples`); noise is dropped. Non-finite samples are ignored.
/// 3. **Fit** each cluster's mean and population covariance into an ellipse
///    `k_sigma · σ + person_radius` per semi-axis ([`Moments::ellipse`]).
/// 4. **Weight** = the cluster's size / all samples represented at that step (non-noise
///    cluster members plus the sparse people below), in both grouping modes, so weights sum to 1
///    before the cap and reduce to the authors' share when nobody is sparse.
/// 5. **Cap** at `max_ellipses`: the heaviest are kept, ties going to the earlier cluster; the
///    slot is ordered heaviest first. Weights are not renormalised after the cap (as the
///    authors), so a capped slot sums to less than 1.
///
/// **fonav's sparse-person rule.** A person with fewer than `min_samples` samples at a step
/// (every person under a deterministic predictor such as CVM, with one sample) cannot form a
/// DBSCAN cluster, so the authors' pipeline would drop them. Instead that person yields one
/// circle of radius `person_radius` at the mean of their samples, weighted by their share of
/// the represented samples; their samples are kept out of the pool so they are not counted
/// twice.
///
/// Slot 0 holds every tracked person's current position as a circle of radius `person_radius`
/// with weight 1; it is not capped. Slots are never padded: the authors' zero padding put
/// phantom obstacles at world (0, 0) (reference §11 D), so a slot here may hold fewer than
/// `max_ellipses` ellipses, or none. With no people the forecast is just an empty slot 0.
///
/// All scratch space is kept in the struct and `out`'s slots are reused, so a warmed-up grouper
/// does not allocate per tick.
#[derive(Debug, Clone)]
pub struct Cgf {
    dbscan: Dbscan,
    k_sigma: f64,
    max_ellipses: usize,
    covariance: CovarianceModel,
    grouping: CgfGrouping,
    person_radius: f64,
    points: Vec<DVec2>,
    /// Where each person's samples sit in `points` (start, end), to find people lost as noise.
    ranges: Vec<(usize, usize)>,
    moments: Vec<Moments>,
    candidates: Vec<Candidate>,
}

/// An ellipse before normalisation: its weight is still the raw sample count.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    ellipse: Ellipse,
    count: usize,
    order: usize,
}

impl Cgf {
    /// A grouper configured by `[cgf]`, padding every ellipse by `person_radius_m`
    /// (`[pedestrian].radius_m`).
    ///
    /// # Panics
    /// If `cfg.eps_m` is not positive and finite (validated configs never are).
    pub fn new(cfg: &CgfConfig, person_radius_m: f64) -> Self {
        Self {
            dbscan: Dbscan::new(cfg.eps_m.get(), cfg.min_samples),
            k_sigma: cfg.k_sigma,
            max_ellipses: cfg.max_ellipses,
            covariance: cfg.covariance,
            grouping: cfg.grouping,
            person_radius: person_radius_m,
            points: Vec::new(),
            ranges: Vec::new(),
            moments: Vec::new(),
            candidates: Vec::new(),
        }
    }

    /// Overrides the DBSCAN radius (metres).
    ///
    /// # Panics
    /// If `eps_m` is not positive and finite.
    pub fn with_eps(mut self, eps_m: f64) -> Self {
        self.dbscan = Dbscan::new(eps_m, self.dbscan.min_samples());
        self
    }

    /// Overrides the DBSCAN core threshold (0 acts as 1).
    pub fn with_min_samples(mut self, min_samples: usize) -> Self {
        self.dbscan = Dbscan::new(self.dbscan.eps(), min_samples);
        self
    }

    /// Overrides the number of standard deviations per semi-axis.
    pub fn with_k_sigma(mut self, k_sigma: f64) -> Self {
        self.k_sigma = k_sigma;
        self
    }

    /// Overrides the cap on ellipses per horizon step.
    pub fn with_max_ellipses(mut self, max_ellipses: usize) -> Self {
        self.max_ellipses = max_ellipses;
        self
    }

    /// Overrides the covariance model.
    pub fn with_covariance(mut self, covariance: CovarianceModel) -> Self {
        self.covariance = covariance;
        self
    }

    /// Overrides the grouping mode.
    pub fn with_grouping(mut self, grouping: CgfGrouping) -> Self {
        self.grouping = grouping;
        self
    }

    /// Overrides the person radius added to every semi-axis (metres).
    pub fn with_person_radius(mut self, person_radius_m: f64) -> Self {
        self.person_radius = person_radius_m;
        self
    }

    /// Fills `slot` with the ellipses of horizon step `step + 1` (`step` indexes the prediction).
    fn fill_step(&mut self, prediction: &Prediction, step: usize, slot: &mut Vec<Ellipse>) {
        self.candidates.clear();
        let min_samples = self.dbscan.min_samples();
        self.points.clear();
        self.ranges.clear();
        for person in &prediction.samples {
            let samples = person.get(step).map_or(&[][..], Vec::as_slice);
            let finite = samples.iter().filter(|p| p.is_finite()).count();
            if finite == 0 {
                continue;
            }
            if finite < min_samples {
                self.push_sparse(samples, finite);
                continue;
            }
            let start = self.points.len();
            self.points.extend(samples.iter().filter(|p| p.is_finite()));
            self.ranges.push((start, self.points.len()));
            if self.grouping == CgfGrouping::PerPerson {
                self.cluster_points();
                self.points.clear();
                self.ranges.clear();
            }
        }
        if self.grouping == CgfGrouping::Pooled {
            self.cluster_points();
        }

        let total: usize = self.candidates.iter().map(|c| c.count).sum();
        // Counts are exact integers, so ties are real ties and go to the earlier candidate.
        self.candidates
            .sort_unstable_by(|a, b| b.count.cmp(&a.count).then(a.order.cmp(&b.order)));
        slot.extend(
            self.candidates
                .iter()
                .take(self.max_ellipses)
                .map(|c| Ellipse {
                    weight: c.count as f64 / total as f64,
                    ..c.ellipse
                }),
        );
    }

    /// Clusters `self.points` and turns every cluster into a candidate.
    fn cluster_points(&mut self) {
        if self.points.is_empty() {
            return;
        }
        self.dbscan.run(&self.points);
        self.moments
            .resize(self.dbscan.clusters(), Moments::default());
        accumulate(
            &self.points,
            self.dbscan.labels().iter().copied(),
            &mut self.moments,
        );
        for m in &self.moments {
            let order = self.candidates.len();
            let ellipse = m.ellipse(self.covariance, self.k_sigma, self.person_radius, 0.0);
            self.candidates.push(Candidate {
                ellipse,
                count: m.count,
                order,
            });
        }
        // fonav's rule: a person whose samples are all noise (spread thinner than eps allows, as
        // nCVM's are far ahead) is still there, as one ellipse fitted to all their samples.
        for &(a, b) in &self.ranges {
            if self.dbscan.labels()[a..b].iter().all(|&l| l == NOISE)
                && let Some(m) = Moments::of(&self.points[a..b])
            {
                let order = self.candidates.len();
                let ellipse = m.ellipse(self.covariance, self.k_sigma, self.person_radius, 0.0);
                self.candidates.push(Candidate {
                    ellipse,
                    count: b - a,
                    order,
                });
            }
        }
    }

    /// The sparse-person circle: too few samples for DBSCAN, but the person is still there.
    fn push_sparse(&mut self, samples: &[DVec2], finite: usize) {
        let sum: DVec2 = samples.iter().filter(|p| p.is_finite()).sum();
        let order = self.candidates.len();
        let ellipse = circle(sum / finite as f64, self.person_radius, 0.0);
        self.candidates.push(Candidate {
            ellipse,
            count: finite,
            order,
        });
    }
}

impl Grouper for Cgf {
    fn group(&mut self, tracks: &[Track], prediction: &Prediction, out: &mut ObstacleForecast) {
        let steps = prediction.samples.iter().map(Vec::len).max().unwrap_or(0);
        // Truncate-then-resize keeps the inner Vecs (and their capacity) of surviving slots.
        out.slots.truncate(steps + 1);
        out.slots.resize_with(steps + 1, Vec::new);
        out.slots.iter_mut().for_each(Vec::clear);

        let radius = self.person_radius;
        let now = tracks
            .iter()
            .filter_map(Track::current)
            .filter(|p| p.is_finite());
        out.slots[0].extend(now.map(|p| circle(p, radius, 1.0)));

        for (step, slot) in out.slots[1..].iter_mut().enumerate() {
            self.fill_step(prediction, step, slot);
        }
    }
}

fn circle(centre: DVec2, radius: f64, weight: f64) -> Ellipse {
    Ellipse {
        centre,
        semi_axes: DVec2::splat(radius),
        angle: 0.0,
        weight,
    }
}
