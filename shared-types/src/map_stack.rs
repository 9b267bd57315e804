//! A tick's probability-map stack, decoded: what the learned predictor did with each tracked
//! person ([`PersonMaps`]) and a view of the maps themselves ([`MapStack`]). The network half
//! produces them, the sampling half consumes them; in the pipeline they cross shared memory as
//! a [`ProbMapStackHeader`](crate::wire::ProbMapStackHeader) and its `f32` slice.

use crate::raster::Grid;

/// What became of one tracked person in a tick's map stack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PersonMaps {
    /// Not predicted (a non-finite or off-map position); no samples.
    Dropped,
    /// Standing still: predicted to stay where they are.
    Standing,
    /// The network's maps, on this crop grid, in the next slot of the stack.
    Mapped(Grid),
    /// The network failed this tick: constant velocity from the track.
    ConstantVelocity,
}

impl PersonMaps {
    /// The same person once inference has failed: maps become [`ConstantVelocity`]
    /// (the consumer must not go blind), anything else stays as it is.
    ///
    /// [`ConstantVelocity`]: PersonMaps::ConstantVelocity
    pub fn without_maps(self) -> Self {
        match self {
            Self::Mapped(_) => Self::ConstantVelocity,
            other => other,
        }
    }
}

/// A stack of probability maps: person-major, `maps_per_person` maps of `map_len` pixels each.
#[derive(Debug, Clone, Copy)]
pub struct MapStack<'a> {
    /// The values.
    pub maps: &'a [f32],
    /// Maps per person (≥ the horizon sampled).
    pub maps_per_person: usize,
    /// Pixels per map.
    pub map_len: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn only_mapped_people_lose_their_maps() {
        let g = Grid::new(DVec2::new(1.0, 2.0), 0.5, 4, 4);
        assert_eq!(
            PersonMaps::Mapped(g).without_maps(),
            PersonMaps::ConstantVelocity
        );
        for p in [
            PersonMaps::Dropped,
            PersonMaps::Standing,
            PersonMaps::ConstantVelocity,
        ] {
            assert_eq!(p.without_maps(), p);
        }
    }
}
