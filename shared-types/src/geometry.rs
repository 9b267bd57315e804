//! Static-map geometry in world metres: convex polygons, inflation, containment, distance and
//! segment queries, all on `parry2d` (f64) so nothing here re-implements a collision library;
//! and nearest points on segments and polylines (reference paths).

use glam::DVec2;
use parry2d_f64::math::Pose;
use parry2d_f64::query::{PointQuery, Ray, RayCast};
use parry2d_f64::shape::ConvexPolygon;
use serde::{Deserialize, Serialize};

mod polyline;
mod validity;

pub use polyline::{Ends, PolylineFoot, closest_on_polyline, closest_on_segment};

use validity::{all_on_one_line, dedup_closed, is_strictly_convex, signed_area, why_not_convex};

/// Why a polygon was refused. Vertex indices count the vertices as given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// No vertices at all.
    #[error("polygon is empty (no vertices)")]
    Empty,
    /// Fewer than three distinct vertices, or all of them on one line.
    #[error(
        "polygon has no area (needs at least 3 vertices not on one line), got {vertices} vertices"
    )]
    Degenerate {
        /// How many vertices were given.
        vertices: usize,
    },
    /// A vertex is NaN or infinite.
    #[error("polygon vertex {index} is not finite: ({x}, {y})")]
    NotFinite {
        /// Index of the bad vertex.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// Two edges that are not neighbours cross or touch.
    #[error(
        "polygon is self-intersecting: edge {}→{} crosses edge {}→{}",
        .first[0], .first[1], .second[0], .second[1]
    )]
    SelfIntersecting {
        /// The first edge, as the indices of its two vertices.
        first: [usize; 2],
        /// The second edge, as the indices of its two vertices.
        second: [usize; 2],
    },
    /// A simple polygon that turns the wrong way at a vertex.
    #[error("polygon is concave at vertex {vertex} (only convex polygons are allowed)")]
    NotConvex {
        /// Index of the vertex where the boundary turns the other way.
        vertex: usize,
    },
}

/// Points this close outside an edge count as on it (rounding of the edge normals), m.
const ON_EDGE_M: f64 = 1e-12;

/// A convex polygon in world metres (counter-clockwise once built).
#[derive(Debug, Clone)]
pub struct Polygon {
    shape: ConvexPolygon,
}

impl Polygon {
    /// Builds a convex polygon from vertices in either winding order; a closing vertex equal
    /// to the first and repeated consecutive vertices are dropped.
    pub fn new(vertices: &[DVec2]) -> Result<Self, GeometryError> {
        for (index, v) in vertices.iter().enumerate() {
            if !v.is_finite() {
                return Err(GeometryError::NotFinite {
                    index,
                    x: v.x,
                    y: v.y,
                });
            }
        }
        if vertices.is_empty() {
            return Err(GeometryError::Empty);
        }
        let degenerate = GeometryError::Degenerate {
            vertices: vertices.len(),
        };
        let (index, mut pts): (Vec<usize>, Vec<DVec2>) = dedup_closed(vertices).into_iter().unzip();
        if pts.len() < 3 || all_on_one_line(&pts) {
            return Err(degenerate);
        }
        let area = signed_area(&pts);
        if area.abs() < 1e-12 || !is_strictly_convex(&pts, area.signum()) {
            return Err(why_not_convex(&index, &pts, area.signum()).unwrap_or(degenerate));
        }
        if area < 0.0 {
            pts.reverse();
        }
        let shape = ConvexPolygon::from_convex_polyline(pts).ok_or(degenerate)?;
        Ok(Self { shape })
    }

    /// An axis-aligned rectangle from its min and max corners.
    pub fn rectangle(min: DVec2, max: DVec2) -> Result<Self, GeometryError> {
        Self::new(&[min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)])
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[DVec2] {
        self.shape.points()
    }

    /// The outward unit normal of each edge (edge i runs from vertex i to vertex i+1).
    pub fn normals(&self) -> &[DVec2] {
        self.shape.normals()
    }

    /// The polygon grown by `margin` metres with mitred corners (shapely `buffer(join=mitre)`),
    /// so a rectangle stays a rectangle.
    pub fn inflated(&self, margin: f64) -> Self {
        Self {
            shape: self.shape.offsetted(margin.max(0.0)),
        }
    }

    /// True when `p` lies inside or on the polygon: behind every edge's outward normal (parry's
    /// `contains_point` runs GJK, and the MPC's costs ask this for every step and polygon).
    pub fn contains(&self, p: DVec2) -> bool {
        let v = self.shape.points();
        self.shape
            .normals()
            .iter()
            .zip(v)
            .all(|(n, a)| n.dot(p - *a) <= ON_EDGE_M)
    }

    /// Euclidean distance from `p` to the polygon; 0 inside.
    pub fn distance(&self, p: DVec2) -> f64 {
        self.shape.distance_to_point(&Pose::IDENTITY, p, true)
    }

    /// Signed distance: negative inside (depth to the nearest edge), positive outside.
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        let proj = self.shape.project_point(&Pose::IDENTITY, p, false);
        let d = (proj.point - p).length();
        if proj.is_inside { -d } else { d }
    }

    /// The closest point of the polygon's boundary to `p`.
    pub fn closest_boundary_point(&self, p: DVec2) -> DVec2 {
        self.shape.project_point(&Pose::IDENTITY, p, false).point
    }

    /// Fraction t ∈ [0, 1] along `a → b` where the segment first touches the polygon.
    pub fn segment_hit(&self, a: DVec2, b: DVec2) -> Option<f64> {
        let d = b - a;
        if d.length_squared() < 1e-24 {
            return self.contains(a).then_some(0.0);
        }
        let ray = Ray::new(a, d);
        self.shape.cast_ray(&Pose::IDENTITY, &ray, 1.0, true)
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (DVec2, DVec2) {
        let v = self.vertices();
        let min = v.iter().fold(DVec2::splat(f64::INFINITY), |m, p| m.min(*p));
        let max = v
            .iter()
            .fold(DVec2::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
        (min, max)
    }
}

/// The raw, serialisable form of a static map: what fonav's map files hold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// Map name (e.g. `warehouse`).
    pub name: String,
    /// The outer boundary, a convex ring in world metres.
    pub boundary: Vec<[f64; 2]>,
    /// Obstacles, each a convex ring in world metres.
    pub obstacles: Vec<Vec<[f64; 2]>>,
}

/// A validated static map: a convex boundary and convex obstacle polygons, world metres.
#[derive(Debug, Clone)]
pub struct StaticMap {
    /// Map name.
    pub name: String,
    /// The outer boundary.
    pub boundary: Polygon,
    /// The obstacles.
    pub obstacles: Vec<Polygon>,
}

/// Which part of a map spec was bad.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{part}: {source}")]
pub struct MapError {
    /// `boundary` or `obstacles[i]`.
    pub part: String,
    /// What was wrong with it.
    pub source: GeometryError,
}

impl StaticMap {
    /// Validates a spec into a map.
    pub fn from_spec(spec: &MapSpec) -> Result<Self, MapError> {
        let ring = |r: &[[f64; 2]]| r.iter().map(|p| DVec2::new(p[0], p[1])).collect::<Vec<_>>();
        let boundary = Polygon::new(&ring(&spec.boundary)).map_err(|source| MapError {
            part: "boundary".into(),
            source,
        })?;
        let obstacles = spec
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                Polygon::new(&ring(o)).map_err(|source| MapError {
                    part: format!("obstacles[{i}]"),
                    source,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            name: spec.name.clone(),
            boundary,
            obstacles,
        })
    }

    /// The serialisable form of this map (vertices as built: counter-clockwise);
    /// [`from_spec`](Self::from_spec) of it gives this map back.
    pub fn to_spec(&self) -> MapSpec {
        let ring = |p: &Polygon| p.vertices().iter().map(|v| v.to_array()).collect();
        MapSpec {
            name: self.name.clone(),
            boundary: ring(&self.boundary),
            obstacles: self.obstacles.iter().map(ring).collect(),
        }
    }

    /// The same map with every obstacle grown by `margin` (the boundary is left as it is).
    pub fn inflated(&self, margin: f64) -> Self {
        Self {
            name: self.name.clone(),
            boundary: self.boundary.clone(),
            obstacles: self.obstacles.iter().map(|o| o.inflated(margin)).collect(),
        }
    }

    /// True when `p` is inside (or on) any obstacle.
    pub fn in_obstacle(&self, p: DVec2) -> bool {
        self.obstacles.iter().any(|o| o.contains(p))
    }

    /// True when `p` is in free space: inside the boundary and outside every obstacle.
    pub fn is_free(&self, p: DVec2) -> bool {
        self.boundary.contains(p) && !self.in_obstacle(p)
    }

    /// Distance from `p` to the nearest obstacle (0 inside one); the boundary is not an obstacle,
    /// as in the authors' static-clearance metric.
    pub fn obstacle_distance(&self, p: DVec2) -> f64 {
        self.obstacles
            .iter()
            .map(|o| o.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// True when the segment `a → b` touches no obstacle.
    pub fn segment_clear(&self, a: DVec2, b: DVec2) -> bool {
        self.obstacles.iter().all(|o| o.segment_hit(a, b).is_none())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_square() -> Polygon {
        Polygon::rectangle(DVec2::ZERO, DVec2::ONE).unwrap()
    }

    #[test]
    fn distance_and_containment_of_a_unit_square() {
        let s = unit_square();
        assert!(s.contains(DVec2::new(0.5, 0.5)));
        assert!(!s.contains(DVec2::new(1.5, 0.5)));
        assert!((s.distance(DVec2::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
        // 3-4-5 triangle to the corner (1, 1).
        assert!((s.distance(DVec2::new(4.0, 5.0)) - 5.0).abs() < 1e-12);
        assert_eq!(s.distance(DVec2::new(0.5, 0.5)), 0.0);
        assert!((s.signed_distance(DVec2::new(0.5, 0.25)) + 0.25).abs() < 1e-12);
    }

    #[test]
    fn containment_agrees_with_parry_inside_outside_and_on_the_boundary() {
        // A hexagon of radius 1 about (2, −1), turned 0.3 rad; a 41 × 41 grid over ±1.5 m
        // (points off the boundary decide alike) and each vertex and edge midpoint (on it).
        let hex: Vec<DVec2> = (0..6)
            .map(|i| {
                let a = 0.3 + i as f64 * std::f64::consts::FRAC_PI_3;
                DVec2::new(2.0 + a.cos(), -1.0 + a.sin())
            })
            .collect();
        let poly = Polygon::new(&hex).unwrap();
        let mut inside = 0;
        for i in 0..41 {
            for j in 0..41 {
                let p = DVec2::new(0.5 + 0.075 * i as f64, -2.5 + 0.075 * j as f64);
                let parry = poly.shape.contains_point(&Pose::IDENTITY, p);
                assert_eq!(poly.contains(p), parry, "{p}");
                inside += usize::from(parry);
            }
        }
        // Area 2.6 m² of the 9.2 m² grid's 1681 points: about 470 inside.
        assert!((400..550).contains(&inside), "{inside}");
        for (a, b) in hex.iter().zip(hex.iter().cycle().skip(1)) {
            assert!(poly.contains(*a) && poly.contains((*a + *b) / 2.0));
        }
    }

    #[test]
    fn inflation_is_mitred() {
        let s = unit_square().inflated(0.25);
        assert_eq!(s.vertices().len(), 4);
        let (min, max) = s.bounds();
        assert!((min - DVec2::splat(-0.25)).length() < 1e-12);
        assert!((max - DVec2::splat(1.25)).length() < 1e-12);
    }

    #[test]
    fn clockwise_input_is_accepted_and_bad_input_refused() {
        let cw = [
            DVec2::new(0.0, 0.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 0.0),
        ];
        assert!(Polygon::new(&cw).unwrap().contains(DVec2::splat(0.5)));
        let bowtie = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
        ];
        assert_eq!(
            Polygon::new(&bowtie).unwrap_err(),
            GeometryError::SelfIntersecting {
                first: [0, 1],
                second: [2, 3]
            }
        );
        assert!(Polygon::new(&[]).unwrap_err() == GeometryError::Empty);
        let line = [DVec2::ZERO, DVec2::ONE, DVec2::splat(2.0)];
        assert!(matches!(
            Polygon::new(&line),
            Err(GeometryError::Degenerate { .. })
        ));
        assert!(matches!(
            Polygon::new(&[DVec2::ZERO]),
            Err(GeometryError::Degenerate { vertices: 1 })
        ));
        let nan = [DVec2::ZERO, DVec2::new(f64::NAN, 0.0), DVec2::ONE];
        assert!(matches!(
            Polygon::new(&nan),
            Err(GeometryError::NotFinite { index: 1, .. })
        ));
    }

    #[test]
    fn refusals_name_the_vertex_or_the_edges() {
        let p = |pts: &[(f64, f64)]| {
            let v: Vec<DVec2> = pts.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
            Polygon::new(&v).unwrap_err()
        };
        // An arrow head pointing into the square at (2, 1): the only concave vertex.
        let arrow = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 1.0), (0.0, 4.0)];
        assert_eq!(p(&arrow), GeometryError::NotConvex { vertex: 3 });
        let mut cw = arrow;
        cw.reverse();
        assert_eq!(p(&cw), GeometryError::NotConvex { vertex: 1 });
        // A repeated vertex and a closing copy of the first: indices stay those as given.
        let closed = [
            (0.0, 0.0),
            (4.0, 0.0),
            (4.0, 4.0),
            (4.0, 4.0),
            (2.0, 1.0),
            (0.0, 4.0),
            (0.0, 0.0),
        ];
        assert_eq!(p(&closed), GeometryError::NotConvex { vertex: 4 });
        // A "Z": edges 1→2 and 3→0 cross at (1, 1).
        let z = [(0.0, 0.0), (2.0, 0.0), (0.0, 2.0), (2.0, 2.0)];
        let err = p(&z);
        assert_eq!(
            err,
            GeometryError::SelfIntersecting {
                first: [1, 2],
                second: [3, 0]
            }
        );
        assert_eq!(
            err.to_string(),
            "polygon is self-intersecting: edge 1→2 crosses edge 3→0"
        );
        // Four points on a line have no area; they are not called self-intersecting.
        let line = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)];
        assert_eq!(p(&line), GeometryError::Degenerate { vertices: 4 });
        assert_eq!(p(&[]).to_string(), "polygon is empty (no vertices)");
        // A pentagram (every second vertex of a regular pentagon) crosses itself.
        let star: Vec<(f64, f64)> = (0..5)
            .map(|k| {
                let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
                (a.cos(), a.sin())
            })
            .collect();
        assert!(matches!(p(&star), GeometryError::SelfIntersecting { .. }));
    }

    #[test]
    fn segment_hits_where_it_enters() {
        let s = unit_square();
        let t = s
            .segment_hit(DVec2::new(-1.0, 0.5), DVec2::new(3.0, 0.5))
            .unwrap();
        assert!((t - 0.25).abs() < 1e-12);
        assert!(
            s.segment_hit(DVec2::new(-1.0, 2.0), DVec2::new(3.0, 2.0))
                .is_none()
        );
    }
}
