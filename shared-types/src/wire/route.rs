//! `RouteMsg`: a robot's route, from a bridge that took it from outside (a ROS 2 `Path`) to
//! that robot's MPC, which drives it as a new episode's task.

use super::{Header, WireError, check_capacity, check_finite};
use bytemuck::{Pod, Zeroable};
use glam::DVec2;
use iceoryx2::prelude::ZeroCopySend;

/// Most route nodes in one message (a bridge thins a planner's dense path to fit).
pub const MAX_ROUTE_NODES: usize = 256;

/// A robot's route: its nodes in order, world metres.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Route")]
pub struct RouteMsg {
    /// Tick, stamp, schema, source.
    pub header: Header,
    /// Which robot drives it.
    pub robot_id: u32,
    /// The episode its robot states carry from the route on (a new number resets the MPC).
    pub episode: u32,
    /// Nodes used in `nodes`.
    pub n_nodes: u32,
    /// Always zero.
    pub _pad: u32,
    /// `nodes[..n_nodes]`: (x, y); the rest are zero.
    pub nodes: [[f64; 2]; MAX_ROUTE_NODES],
}

impl Default for RouteMsg {
    fn default() -> Self {
        Self {
            header: Header::default(),
            robot_id: 0,
            episode: 0,
            n_nodes: 0,
            _pad: 0,
            nodes: [[0.0; 2]; MAX_ROUTE_NODES],
        }
    }
}

impl RouteMsg {
    const MESSAGE: &str = "Route";

    /// Overwrites `self` with `route`; fails (unchanged) with fewer than two nodes or more than
    /// [`MAX_ROUTE_NODES`].
    pub fn fill_from_route(
        &mut self,
        header: Header,
        robot_id: u32,
        episode: u32,
        route: &[DVec2],
    ) -> Result<(), WireError> {
        check_capacity(Self::MESSAGE, "route nodes", route.len(), MAX_ROUTE_NODES)?;
        if route.len() < 2 {
            return Err(WireError::OutOfRange {
                message: Self::MESSAGE,
                field: "n_nodes",
                index: 0,
                value: route.len() as f64,
                expected: "at least two nodes",
            });
        }
        *self = Self {
            header,
            robot_id,
            episode,
            n_nodes: route.len() as u32,
            ..Self::default()
        };
        for (dst, p) in self.nodes.iter_mut().zip(route) {
            *dst = [p.x, p.y];
        }
        Ok(())
    }

    /// Checks schema, the node count and finiteness.
    pub fn validate(&self) -> Result<(), WireError> {
        self.header.validate(Self::MESSAGE)?;
        let n = self.n_nodes as usize;
        check_capacity(Self::MESSAGE, "route nodes", n, MAX_ROUTE_NODES)?;
        if n < 2 {
            return Err(WireError::OutOfRange {
                message: Self::MESSAGE,
                field: "n_nodes",
                index: 0,
                value: n as f64,
                expected: "at least two nodes",
            });
        }
        for (i, p) in self.nodes[..n].iter().enumerate() {
            check_finite(Self::MESSAGE, "nodes", i, p)?;
        }
        Ok(())
    }

    /// Validates, then writes the nodes into `out` and returns the episode.
    pub fn to_route(&self, out: &mut Vec<DVec2>) -> Result<u32, WireError> {
        self.validate()?;
        out.clear();
        out.extend(
            self.nodes[..self.n_nodes as usize]
                .iter()
                .map(|p| DVec2::new(p[0], p[1])),
        );
        Ok(self.episode)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_route_round_trips_and_bad_ones_are_refused() {
        let route = [DVec2::new(0.0, 0.0), DVec2::new(3.0, 4.0)];
        let mut m = RouteMsg::default();
        m.fill_from_route(Header::at(5, 0, 1), 0, 2, &route)
            .unwrap();
        let mut out = Vec::new();
        assert_eq!(m.to_route(&mut out), Ok(2));
        assert_eq!(out, route);
        assert!(
            m.fill_from_route(Header::at(5, 0, 1), 0, 2, &route[..1])
                .is_err()
        );
        m.nodes[1][0] = f64::NAN;
        assert!(matches!(
            m.to_route(&mut out),
            Err(WireError::NonFinite { .. })
        ));
        m.n_nodes = MAX_ROUTE_NODES as u32 + 1;
        assert!(matches!(m.validate(), Err(WireError::OverCapacity { .. })));
    }
}
