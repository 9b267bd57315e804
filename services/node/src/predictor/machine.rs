//! The predictor's per-tick logic with no iceoryx2 in it: tracks in; out, the header of the
//! tick's map stack and the maps the network writes into a caller-given (loaned) slice.
//!
//! Generic over [`Inference`] so that tick selection, the stack header and the failure
//! downgrade are tested without ONNX Runtime.

use fonav_ipc::read_tracks;
use fonav_predictor::energy::MapInference;
use fonav_shared_types::wire::{Header, MAX_PEOPLE, ProbMapStackHeader, Tracks, WireError};
use fonav_shared_types::{PersonMaps, Track};
use std::mem::MaybeUninit;

/// The network step of a predictor tick, as [`MapInference`] does it.
pub trait Inference {
    /// Maps per person in the output (N of the slice).
    fn maps_per_person(&self) -> usize;
    /// Decides what becomes of each track (`people[i]` of `tracks[i]`) and writes the input
    /// of those the network runs for.
    fn prepare(&mut self, tracks: &[Track], people: &mut Vec<PersonMaps>);
    /// Length of the output slice for the prepared people.
    fn output_len(&self) -> usize;
    /// Runs the network into `out` (exactly [`output_len`](Self::output_len) long); on `Ok`
    /// every element has been written.
    fn infer(&mut self, out: &mut [MaybeUninit<f32>]) -> Result<(), fonav_predictor::Error>;
    /// Turns the first `horizon` maps of each person in `out` into probabilities, in place.
    fn to_probabilities(&self, horizon: usize, threshold_ratio: f64, out: &mut [f32]);
    /// ONNX Runtime time per person of the latest call, µs.
    fn last_per_person_us(&self) -> u64;
}

impl Inference for MapInference {
    fn maps_per_person(&self) -> usize {
        MapInference::maps_per_person(self)
    }

    fn prepare(&mut self, tracks: &[Track], people: &mut Vec<PersonMaps>) {
        MapInference::prepare(self, tracks, people);
    }

    fn output_len(&self) -> usize {
        MapInference::output_len(self)
    }

    fn infer(&mut self, out: &mut [MaybeUninit<f32>]) -> Result<(), fonav_predictor::Error> {
        MapInference::infer(self, out)
    }

    fn to_probabilities(&self, horizon: usize, threshold_ratio: f64, out: &mut [f32]) {
        MapInference::to_probabilities(self, horizon, threshold_ratio, out);
    }

    fn last_per_person_us(&self) -> u64 {
        MapInference::last_per_person_us(self)
    }
}

/// The predictor's state between ticks. A tick runs [`prepare`](Self::prepare), then
/// [`infer`](Self::infer) into a slice of the length it returned, then (on success)
/// [`to_probabilities`](Self::to_probabilities), and sends [`header`](Self::header) with it.
#[derive(Debug)]
pub struct PredictorMachine<I> {
    inference: I,
    horizon: usize,
    threshold_ratio: f64,
    tracks: Vec<Track>,
    people: Vec<PersonMaps>,
    /// The tick of the latest tracks accepted since the last [`take_tick`](Self::take_tick).
    fresh: Option<u64>,
    header: ProbMapStackHeader,
}

impl<I: Inference> PredictorMachine<I> {
    /// A machine converting the first `horizon` maps of each person with `threshold_ratio`.
    pub fn new(inference: I, horizon: usize, threshold_ratio: f64) -> Self {
        Self {
            inference,
            horizon,
            threshold_ratio,
            tracks: Vec::new(),
            people: Vec::new(),
            fresh: None,
            header: ProbMapStackHeader::default(),
        }
    }

    /// Reads a tracks message into the held tracks. A refused one leaves the tracks accepted
    /// before it in place (and still to be answered).
    pub fn on_tracks(&mut self, msg: &Tracks) -> Result<(), WireError> {
        read_tracks(msg, &mut self.tracks)?;
        self.fresh = Some(msg.header.tick);
        Ok(())
    }

    /// The tick to answer now: that of the latest tracks accepted since the last call. Older
    /// ones that arrived in the same wake-up are skipped: a stack for a past tick is useless.
    pub fn take_tick(&mut self) -> Option<u64> {
        self.fresh.take()
    }

    /// Prepares the stack of `header.tick` for the held tracks (the first [`MAX_PEOPLE`]) and
    /// fills its header; returns the length of the slice [`infer`](Self::infer) writes. Fails
    /// when the header cannot describe the stack (the tick is then not answered).
    pub fn prepare(&mut self, header: Header) -> Result<usize, WireError> {
        let tracks = &self.tracks[..self.tracks.len().min(MAX_PEOPLE)];
        self.inference.prepare(tracks, &mut self.people);
        let maps = self.inference.maps_per_person();
        self.header
            .fill_from_people(header, maps, &self.people, tracks)?;
        Ok(self.inference.output_len())
    }

    /// Runs the network into `out`. On failure the header falls back to constant velocity
    /// (see [`ProbMapStackHeader::drop_maps`]): `out` is to be discarded and the header sent
    /// with an empty slice, so the grouper does not go blind.
    pub fn infer(&mut self, out: &mut [MaybeUninit<f32>]) -> Result<(), fonav_predictor::Error> {
        let result = self.inference.infer(out);
        if result.is_err() {
            self.header.drop_maps();
        }
        result
    }

    /// Converts the maps [`infer`](Self::infer) wrote into probabilities, in place.
    pub fn to_probabilities(&self, out: &mut [f32]) {
        self.inference
            .to_probabilities(self.horizon, self.threshold_ratio, out);
    }

    /// The header to send, stamped `stamp_ns`.
    pub fn header(&mut self, stamp_ns: u64) -> ProbMapStackHeader {
        self.header.header.stamp_ns = stamp_ns;
        self.header
    }

    /// The tick's ONNX Runtime time per person, µs, if it ran the network.
    pub fn inference_us(&self) -> Option<u64> {
        (!self.tracks.is_empty() && self.inference.output_len() > 0)
            .then(|| self.inference.last_per_person_us())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_shared_types::raster::Grid;
    use fonav_shared_types::wire::{
        TRACK_CONSTANT_VELOCITY, TRACK_DROPPED, TRACK_MAPPED, TRACK_STANDING,
    };
    use glam::DVec2;

    /// A stand-in network: a track with one position stands, one left of x = 0 is dropped, the
    /// rest get 2 maps of 2×2 cells on a 1 m grid with its corner at their position; every map
    /// value is the person's slot + 1. It fails when told to.
    #[derive(Debug, Default)]
    struct Fake {
        fed: usize,
        fail: bool,
    }

    impl Inference for Fake {
        fn maps_per_person(&self) -> usize {
            2
        }

        fn prepare(&mut self, tracks: &[Track], people: &mut Vec<PersonMaps>) {
            people.clear();
            self.fed = 0;
            for t in tracks {
                let now = t.history[t.history.len() - 1];
                people.push(if t.history.len() == 1 {
                    PersonMaps::Standing
                } else if now.x < 0.0 {
                    PersonMaps::Dropped
                } else {
                    self.fed += 1;
                    PersonMaps::Mapped(Grid::new(now, 1.0, 2, 2))
                });
            }
        }

        fn output_len(&self) -> usize {
            self.fed * 2 * 4
        }

        fn infer(&mut self, out: &mut [MaybeUninit<f32>]) -> Result<(), fonav_predictor::Error> {
            if self.fail {
                return Err(fonav_predictor::Error::Inference("out of memory".into()));
            }
            for (i, v) in out.iter_mut().enumerate() {
                v.write((i / 8 + 1) as f32);
            }
            Ok(())
        }

        fn to_probabilities(&self, horizon: usize, _: f64, out: &mut [f32]) {
            // Halves the first `horizon` maps of each person, so the test sees it ran.
            for person in out.chunks_mut(8) {
                person[..horizon * 4].iter_mut().for_each(|v| *v /= 2.0);
            }
        }

        fn last_per_person_us(&self) -> u64 {
            1_500
        }
    }

    fn tracks(tick: u64, people: &[(u32, &[(f64, f64)])]) -> Tracks {
        let tracks: Vec<Track> = people
            .iter()
            .map(|&(id, h)| Track {
                id,
                history: h.iter().map(|&(x, y)| DVec2::new(x, y)).collect(),
            })
            .collect();
        Tracks::from_tracks(Header::at(tick, 0, 0), &tracks).unwrap()
    }

    /// Person 4 walks at (1, 2), 6 stands at (3, 3), 9 walks off the map at (-1, 0).
    fn three(tick: u64) -> Tracks {
        tracks(
            tick,
            &[
                (4, &[(0.0, 2.0), (1.0, 2.0)]),
                (6, &[(3.0, 3.0)]),
                (9, &[(0.0, 0.0), (-1.0, 0.0)]),
            ],
        )
    }

    #[test]
    fn the_latest_accepted_tracks_are_answered_once() {
        let mut m = PredictorMachine::new(Fake::default(), 1, 0.01);
        assert_eq!(m.take_tick(), None);
        m.on_tracks(&three(5)).unwrap();
        m.on_tracks(&tracks(6, &[(4, &[(0.0, 2.0), (1.0, 2.0)])]))
            .unwrap();
        let mut bad = three(7);
        bad.header.schema = 0;
        assert!(matches!(
            m.on_tracks(&bad),
            Err(WireError::SchemaMismatch { .. })
        ));
        // Tick 5 is skipped, the refused tick 7 changes nothing: tick 6 with its one person.
        assert_eq!(m.take_tick(), Some(6));
        assert_eq!(m.take_tick(), None);
        assert_eq!(m.prepare(Header::at(6, 0, 1)), Ok(8));
        assert_eq!(m.header(0).n_tracks, 1);
    }

    #[test]
    fn a_tick_sends_every_track_status_and_the_mapped_crops() {
        let mut m = PredictorMachine::new(Fake::default(), 1, 0.01);
        m.on_tracks(&three(3)).unwrap();
        let tick = m.take_tick().unwrap();
        // One mapped person: 2 maps of 2×2.
        let len = m.prepare(Header::at(tick, 0, 1)).unwrap();
        assert_eq!(len, 8);
        let mut out = [MaybeUninit::uninit(); 8];
        m.infer(&mut out).unwrap();
        // SAFETY: `infer` returned Ok, so it wrote every element.
        let mut maps = out.map(|v| unsafe { v.assume_init() });
        m.to_probabilities(&mut maps);
        // The first (horizon 1) map halved, the second as written.
        assert_eq!(maps, [0.5, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0, 1.0]);
        let h = m.header(1_234);
        assert_eq!((h.header.tick, h.header.stamp_ns), (3, 1_234));
        assert_eq!(
            h.track_status[..3],
            [TRACK_MAPPED, TRACK_STANDING, TRACK_DROPPED]
        );
        assert_eq!((h.n_tracks, h.n_people, h.maps_per_person), (3, 1, 2));
        assert_eq!(
            (h.people[0].id, h.people[0].min_x, h.people[0].min_y),
            (4, 1.0, 2.0)
        );
        assert_eq!(h.validate_with_payload(8), Ok(()));
        assert_eq!(m.inference_us(), Some(1_500));
    }

    #[test]
    fn failed_inference_sends_constant_velocity_with_no_maps() {
        let fake = Fake {
            fail: true,
            ..Fake::default()
        };
        let mut m = PredictorMachine::new(fake, 1, 0.01);
        m.on_tracks(&three(3)).unwrap();
        let tick = m.take_tick().unwrap();
        let len = m.prepare(Header::at(tick, 0, 1)).unwrap();
        let mut out = vec![MaybeUninit::uninit(); len];
        assert!(m.infer(&mut out).is_err());
        let h = m.header(0);
        assert_eq!(
            h.track_status[..3],
            [TRACK_CONSTANT_VELOCITY, TRACK_STANDING, TRACK_DROPPED]
        );
        assert_eq!((h.n_tracks, h.n_people), (3, 0));
        assert_eq!(h.validate_with_payload(0), Ok(()));
    }

    #[test]
    fn no_network_run_no_inference_time() {
        let mut m = PredictorMachine::new(Fake::default(), 1, 0.01);
        // Only a standing person: statuses but no maps.
        m.on_tracks(&tracks(2, &[(6, &[(3.0, 3.0)])])).unwrap();
        let tick = m.take_tick().unwrap();
        assert_eq!(m.prepare(Header::at(tick, 0, 1)), Ok(0));
        let h = m.header(0);
        assert_eq!((h.n_tracks, h.n_people, h.slice_len()), (1, 0, 0));
        assert_eq!(m.inference_us(), None);
    }
}
