//! The grouper's per-tick logic with no iceoryx2 in it: tracks and map stacks in, the tick's
//! [`ObstacleForecast`] out (the loop copies it into the loaned `EllipseSet`).
//!
//! A stack is answered with the tracks of its own tick, which arrive on another topic and may
//! come before or after it: [`ByTick`] holds the last two ticks' tracks.

use fonav_grouper::Cgf;
use fonav_ipc::{ByTick, read_tracks};
use fonav_predictor::energy::MapSampler;
use fonav_shared_types::wire::{ProbMapStackHeader, Tracks, WireError};
use fonav_shared_types::{Grouper, ObstacleForecast, PersonMaps, Prediction, Track};

/// Why a map stack was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StackRefused {
    /// The header or the payload length is invalid.
    #[error("map stack refused: {0}")]
    Wire(#[from] WireError),
    /// The stack answers another number of tracks than its tick has.
    #[error("map stack of tick {tick} answers {stack} tracks, the tracks have {tracks}")]
    TrackCount {
        /// The stack's tick.
        tick: u64,
        /// Tracks the stack answers.
        stack: u32,
        /// Tracks held for that tick.
        tracks: usize,
    },
}

/// What became of a map stack offered to [`GrouperMachine::on_stack`].
#[derive(Debug)]
pub enum Stack<'m> {
    /// Sampled: the payload is no longer needed; [`Sampled::group`] gives the forecast.
    Sampled(Sampled<'m>),
    /// The tracks of its tick have not arrived: keep the stack and offer it again later.
    Wait,
    /// Older than the tracks held, so it can never be matched: dropped.
    Stale,
    /// Refused (the loop logs why).
    Refused(StackRefused),
}

/// A sampled stack, to be grouped.
#[derive(Debug)]
pub struct Sampled<'m> {
    machine: &'m mut GrouperMachine,
    tick: u64,
}

impl<'m> Sampled<'m> {
    /// The stack's tick.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Clusters the samples (CGF) into the tick's forecast.
    pub fn group(self) -> &'m ObstacleForecast {
        let m = self.machine;
        // Held: `on_stack` found them, and nothing can refill `tracks` while `self` borrows
        // the machine.
        let tracks = m.tracks.get(self.tick).map_or(&[][..], Vec::as_slice);
        m.cgf.group(tracks, &m.prediction, &mut m.forecast);
        &m.forecast
    }
}

/// The grouper's state between ticks. Its buffers grow to the largest crowd seen and are then
/// reused.
#[derive(Debug)]
pub struct GrouperMachine {
    tracks: ByTick<Vec<Track>>,
    sampler: MapSampler,
    cgf: Cgf,
    horizon: usize,
    people: Vec<PersonMaps>,
    prediction: Prediction,
    forecast: ObstacleForecast,
}

impl GrouperMachine {
    /// A machine sampling `horizon` steps per person with `sampler` and grouping with `cgf`.
    pub fn new(sampler: MapSampler, cgf: Cgf, horizon: usize) -> Self {
        Self {
            tracks: ByTick::default(),
            sampler,
            cgf,
            horizon,
            people: Vec::new(),
            prediction: Prediction::default(),
            forecast: ObstacleForecast::default(),
        }
    }

    /// Holds the tracks of a tick (a refused message holds nothing for its tick).
    pub fn on_tracks(&mut self, msg: &Tracks) -> Result<(), WireError> {
        self.tracks.fill(msg.header.tick, |t| read_tracks(msg, t))
    }

    /// Samples a map stack (`header` and its slice `payload`) for the tracks of its tick.
    pub fn on_stack(&mut self, header: &ProbMapStackHeader, payload: &[f32]) -> Stack<'_> {
        // One validation of header and payload; `people` is refilled even for a stack that
        // then waits (rare), which keeps the decode in one call.
        let stack = match header.decode(payload, &mut self.people) {
            Ok(stack) => stack,
            Err(e) => return Stack::Refused(e.into()),
        };
        let tick = header.header.tick;
        let Some(tracks) = self.tracks.get(tick) else {
            return if self.tracks.passed(tick) {
                Stack::Stale
            } else {
                Stack::Wait
            };
        };
        if header.n_tracks as usize != tracks.len() {
            return Stack::Refused(StackRefused::TrackCount {
                tick,
                stack: header.n_tracks,
                tracks: tracks.len(),
            });
        }
        self.sampler.sample(
            tracks,
            &self.people,
            stack,
            self.horizon,
            &mut self.prediction,
        );
        Stack::Sampled(Sampled {
            machine: self,
            tick,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_rt_config::Config;
    use fonav_shared_types::raster::Grid;
    use fonav_shared_types::wire::Header;
    use fonav_shared_types::{Ellipse, PersonMaps};
    use glam::DVec2;

    /// Default `[cgf]` (eps 0.5 m, 10 samples a cluster, 3 σ), 100 samples a map, people of
    /// radius 0.2 m, horizon `horizon`.
    fn machine(horizon: usize) -> GrouperMachine {
        let cfg = Config::builder().build().unwrap();
        let sampler = MapSampler::new(cfg.predictor.samples_per_map, 1);
        GrouperMachine::new(sampler, Cgf::new(&cfg.cgf, 0.2), horizon)
    }

    /// Person 4, now at (1, 3).
    fn tracks(tick: u64) -> Tracks {
        let t = Track {
            id: 4,
            history: vec![DVec2::new(0.5, 3.0), DVec2::new(1.0, 3.0)],
        };
        Tracks::from_tracks(Header::at(tick, 0, 0), &[t]).unwrap()
    }

    /// Person 4's stack on a 4×4 grid of 1 m cells with its corner at the origin: two maps,
    /// each with all its mass in one cell.
    fn stack(tick: u64) -> (ProbMapStackHeader, Vec<f32>) {
        let grid = Grid::new(DVec2::ZERO, 1.0, 4, 4);
        let person = Track {
            id: 4,
            history: vec![DVec2::new(1.0, 3.0)],
        };
        let h = ProbMapStackHeader::from_people(
            Header::at(tick, 0, 0),
            2,
            &[PersonMaps::Mapped(grid)],
            &[person],
        )
        .unwrap();
        let mut maps = vec![0.0; 2 * 16];
        // Step 1: column 2 of row 1 (rows count down from the top, y = 4).
        maps[4 + 2] = 1.0;
        // Step 2: column 3 of row 0.
        maps[16 + 3] = 1.0;
        (h, maps)
    }

    fn disc(x: f64, y: f64, weight: f64) -> Ellipse {
        Ellipse {
            centre: DVec2::new(x, y),
            semi_axes: DVec2::splat(0.2),
            angle: 0.0,
            weight,
        }
    }

    #[test]
    fn all_the_mass_in_one_cell_is_a_disc_at_its_centre() {
        let mut m = machine(2);
        m.on_tracks(&tracks(7)).unwrap();
        let (h, maps) = stack(7);
        let Stack::Sampled(s) = m.on_stack(&h, &maps) else {
            panic!("the tracks of tick 7 are held");
        };
        assert_eq!(s.tick(), 7);
        let f = s.group();
        // Slot 0: the person now. Then 100 samples on one cell centre: σ = 0, so the person's
        // radius alone, weight 1.
        assert_eq!(
            f.slots,
            [
                vec![disc(1.0, 3.0, 1.0)],
                vec![disc(2.5, 2.5, 1.0)],
                vec![disc(3.5, 3.5, 1.0)]
            ]
        );
    }

    #[test]
    fn a_stack_waits_for_its_tracks_and_a_stale_one_is_dropped() {
        let mut m = machine(2);
        let (h, maps) = stack(7);
        assert!(matches!(m.on_stack(&h, &maps), Stack::Wait));
        m.on_tracks(&tracks(6)).unwrap();
        assert!(matches!(m.on_stack(&h, &maps), Stack::Wait));
        m.on_tracks(&tracks(7)).unwrap();
        assert!(matches!(m.on_stack(&h, &maps), Stack::Sampled(_)));
        // Tracks of 8 and 9 held: tick 7's slot holds 9, so 7 can never be matched.
        m.on_tracks(&tracks(8)).unwrap();
        m.on_tracks(&tracks(9)).unwrap();
        assert!(matches!(m.on_stack(&h, &maps), Stack::Stale));
    }

    #[test]
    fn a_stack_for_other_tracks_or_with_a_short_payload_is_refused() {
        let mut m = machine(2);
        let two = [4, 5].map(|id| Track {
            id,
            history: vec![DVec2::new(1.0, 3.0)],
        });
        m.on_tracks(&Tracks::from_tracks(Header::at(7, 0, 0), &two).unwrap())
            .unwrap();
        let (h, maps) = stack(7);
        let Stack::Refused(why) = m.on_stack(&h, &maps) else {
            panic!("one track answered, two held");
        };
        assert_eq!(
            why,
            StackRefused::TrackCount {
                tick: 7,
                stack: 1,
                tracks: 2
            }
        );
        let Stack::Refused(why) = m.on_stack(&h, &maps[..31]) else {
            panic!("31 of 32 values");
        };
        assert!(matches!(
            why,
            StackRefused::Wire(WireError::PayloadLength {
                expected: 32,
                found: 31,
                ..
            })
        ));
    }
}
