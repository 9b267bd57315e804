//! Scene rasterisation: renders a static map's free space onto a pixel grid placed anywhere in
//! the world. It replaces the authors' `background.png` (and its crops), so the predictor's
//! input image comes from the same polygons the simulator collides with.
//!
//! A pixel is classified by its centre alone: it is free when [`StaticMap::is_free`] holds at
//! its [`Grid::pixel_centre`]. Polygons are closed, as in [`Polygon::contains`], and a centre
//! within 1e-9 m of an outline counts as on it (so inside an obstacle, and inside the boundary).
//! Exact ties are common: at a map's native resolution the authors' boxes have half-pixel corners
//! and so pass through pixel centres, and this rule keeps such pixels from depending on float
//! rounding (occupied, the conservative side).

use crate::geometry::{Polygon, StaticMap};
use glam::DVec2;
use std::io::Write as _;
use std::path::Path;

/// A pixel centre this close (metres) to an outline counts as on it. Far above the rounding of
/// pixel-centre arithmetic (~1e-14 m on maps tens of metres wide), far below any real geometry.
pub const EDGE_TOLERANCE_M: f64 = 1e-9;

/// Float noise (in pixels) ignored when [`Grid::covering`] rounds an extent up to whole pixels.
const COVER_SLACK_PX: f64 = 1e-6;

/// A raster grid placed in the world: row 0 is the TOP row (largest y), column 0 the left
/// (smallest x), as in an image file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// World `(x_min, y_min)` of the grid's outer corner (the bottom-left corner of the
    /// bottom-left pixel), metres.
    pub min: DVec2,
    /// Metres per pixel (pixels are square).
    pub resolution: f64,
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
}

impl Grid {
    /// A grid whose outer bottom-left corner is `min`.
    ///
    /// # Panics
    /// If `min` is not finite or `resolution` is not a positive finite number: every pixel
    /// position would be meaningless.
    pub fn new(min: DVec2, resolution: f64, width: usize, height: usize) -> Self {
        assert!(min.is_finite(), "grid corner must be finite, got {min}");
        assert!(
            resolution.is_finite() && resolution > 0.0,
            "grid resolution must be positive, got {resolution}"
        );
        Self {
            min,
            resolution,
            width,
            height,
        }
    }

    /// A grid whose middle is `centre`, e.g. a crop around an agent.
    ///
    /// # Panics
    /// As [`Grid::new`].
    pub fn centred(centre: DVec2, resolution: f64, width: usize, height: usize) -> Self {
        let half = DVec2::new(width as f64, height as f64) * resolution * 0.5;
        Self::new(centre - half, resolution, width, height)
    }

    /// The grid over the bounds of `map`'s boundary, `ceil(extent / resolution)` pixels each
    /// way; float noise below 1e-6 px is ignored, so that e.g. 16.05 m at 0.05 m/px gives the
    /// authors' 321 px, not 322.
    ///
    /// Its pixel centres sit at the source image's half-integer pixel coordinates, which is where
    /// the authors' half-pixel box corners lie, so each box gains a pixel row and column by the
    /// tie rule. The authors' `background.png` centres its pixels on integer coordinates; to
    /// reproduce it pixel for pixel, move `min` by `(-resolution / 2, +resolution / 2)`.
    ///
    /// # Panics
    /// As [`Grid::new`].
    pub fn covering(map: &StaticMap, resolution: f64) -> Self {
        let (lo, hi) = map.boundary.bounds();
        let px = |extent: f64| (extent / resolution - COVER_SLACK_PX).ceil().max(0.0) as usize;
        Self::new(lo, resolution, px(hi.x - lo.x), px(hi.y - lo.y))
    }

    /// World `(x_max, y_max)` of the grid's outer top-right corner.
    pub fn max(&self) -> DVec2 {
        self.min + DVec2::new(self.width as f64, self.height as f64) * self.resolution
    }

    /// Continuous pixel coordinates `(col, row)` of a world point; pixel `(c, r)` spans
    /// `[c, c+1) × [r, r+1)`, its centre is `(c + 0.5, r + 0.5)`.
    pub fn world_to_pixel(&self, p: DVec2) -> DVec2 {
        DVec2::new(
            (p.x - self.min.x) / self.resolution,
            (self.max().y - p.y) / self.resolution,
        )
    }

    /// World position of continuous pixel coordinates `(col, row)`; the inverse of
    /// [`Grid::world_to_pixel`].
    pub fn pixel_to_world(&self, px: DVec2) -> DVec2 {
        DVec2::new(
            self.min.x + px.x * self.resolution,
            self.max().y - px.y * self.resolution,
        )
    }

    /// World position of the centre of pixel `(col, row)`: the point that decides its value.
    pub fn pixel_centre(&self, col: usize, row: usize) -> DVec2 {
        self.pixel_to_world(DVec2::new(col as f64 + 0.5, row as f64 + 0.5))
    }

    /// The pixel `(col, row)` containing `p`, or `None` when `p` is outside the grid (or NaN).
    pub fn cell_of(&self, p: DVec2) -> Option<(usize, usize)> {
        let px = self.world_to_pixel(p);
        let inside =
            px.x >= 0.0 && px.y >= 0.0 && px.x < self.width as f64 && px.y < self.height as f64;
        inside.then_some((px.x as usize, px.y as usize))
    }

    /// Inclusive column and row ranges of the pixels whose centres may lie in the world box
    /// `[lo, hi]`, or `None` if none can. One pixel of slack each way keeps the range a superset
    /// despite rounding; the per-pixel test decides the rest.
    fn pixel_span(&self, lo: DVec2, hi: DVec2) -> Option<([usize; 2], [usize; 2])> {
        if self.width == 0 || self.height == 0 {
            return None;
        }
        let top_left = self.world_to_pixel(DVec2::new(lo.x, hi.y));
        let bottom_right = self.world_to_pixel(DVec2::new(hi.x, lo.y));
        let span = |a: f64, b: f64, n: usize| {
            let first = ((a - 0.5).ceil() - 1.0).max(0.0);
            let last = ((b - 0.5).floor() + 1.0).min(n as f64 - 1.0);
            (first <= last).then_some([first as usize, last as usize])
        };
        Some((
            span(top_left.x, bottom_right.x, self.width)?,
            span(top_left.y, bottom_right.y, self.height)?,
        ))
    }
}

/// Largest signed distance from `p` to the lines of `poly`'s edges: negative inside, positive
/// outside, near zero only near the outline. Allocation-free and a few flops per edge, where
/// `Polygon::contains` runs GJK (which also leaves exact ties to rounding).
fn edge_margin(poly: &Polygon, p: DVec2) -> f64 {
    poly.vertices()
        .iter()
        .zip(poly.normals())
        .map(|(v, n)| n.dot(p - *v))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// `Polygon::contains` with the module's tie rule: on (or within tolerance of) the outline is
/// inside.
fn inside(poly: &Polygon, p: DVec2) -> bool {
    edge_margin(poly, p) <= EDGE_TOLERANCE_M
}

/// Renders free = 1.0, occupied (outside the boundary or inside any obstacle, tested at the
/// pixel centre with the module's tie rule) = 0.0; row-major, `grid.width * grid.height`
/// values, row 0 (the top) first.
pub fn rasterise(map: &StaticMap, grid: &Grid) -> Vec<f32> {
    let mut out = vec![0.0; grid.width * grid.height];
    rasterise_into(map, grid, &mut out);
    out
}

/// [`rasterise`] into a caller-owned buffer, without allocating (for per-step crops).
///
/// # Panics
/// If `out.len() != grid.width * grid.height`.
pub fn rasterise_into(map: &StaticMap, grid: &Grid, out: &mut [f32]) {
    assert_eq!(
        out.len(),
        grid.width * grid.height,
        "raster buffer holds {} values, the {}x{} grid needs {}",
        out.len(),
        grid.width,
        grid.height,
        grid.width * grid.height
    );

    // Boundary. It is convex, so a grid whose four outer corners are all well inside it lies
    // wholly inside: the common case for crops, filled without a single test.
    let (lo, hi) = (grid.min, grid.max());
    let corners = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    if corners
        .iter()
        .all(|c| edge_margin(&map.boundary, *c) < -EDGE_TOLERANCE_M)
    {
        out.fill(1.0);
    } else {
        out.fill(0.0);
        paint(&map.boundary, grid, out, 1.0);
    }
    for obstacle in &map.obstacles {
        paint(obstacle, grid, out, 0.0);
    }
}

/// Sets to `value` every pixel whose centre is inside the convex `poly` (tie rule included).
///
/// Row by row: the half-planes cut the row's centre line to one interval, whose interior
/// columns are filled outright; only the two or so columns at each end are tested pixel by
/// pixel, so the result is exactly the per-pixel rule at the cost of a few flops per row.
fn paint(poly: &Polygon, grid: &Grid, out: &mut [f32], value: f32) {
    let (p_lo, p_hi) = poly.bounds();
    let Some(([c0, c1], [r0, r1])) = grid.pixel_span(p_lo, p_hi) else {
        return;
    };
    let (first, last) = (c0 as f64, c1 as f64);
    let w = grid.width;
    for r in r0..=r1 {
        let y = grid.pixel_centre(c0, r).y;
        // Each edge n·(p - v) <= tol reads n.x * x <= t along the row.
        let (mut xl, mut xr) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut empty = false;
        for (v, n) in poly.vertices().iter().zip(poly.normals()) {
            let t = EDGE_TOLERANCE_M + n.dot(*v) - n.y * y;
            if n.x > 0.0 {
                xr = xr.min(t / n.x);
            } else if n.x < 0.0 {
                xl = xl.max(t / n.x);
            } else if t < 0.0 {
                empty = true;
            }
        }
        if empty {
            continue;
        }
        // Columns whose centres fall in [xl, xr], up to rounding.
        let a = ((xl - grid.min.x) / grid.resolution - 0.5).ceil();
        let b = ((xr - grid.min.x) / grid.resolution - 0.5).floor();
        let row = &mut out[r * w..(r + 1) * w];
        let (fill_from, fill_to) = ((a + 1.0).max(first), (b - 1.0).min(last));
        if fill_from <= fill_to {
            row[fill_from as usize..=fill_to as usize].fill(value);
        }
        for c in [a - 1.0, a, b, b + 1.0] {
            if c >= first && c <= last && inside(poly, grid.pixel_centre(c as usize, r)) {
                row[c as usize] = value;
            }
        }
    }
}

/// Maps raster values to 8-bit grey (0.0 → 0 black, 1.0 → 255 white); values are clamped to
/// [0, 1] and NaN becomes 0, so any float image can be looked at.
pub fn to_gray8(values: &[f32]) -> Vec<u8> {
    values
        .iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect()
}

/// Writes `values` (laid out as [`rasterise`] returns them) as a binary PGM (P5) image, for
/// looking at a raster with any image viewer.
///
/// # Errors
/// `InvalidInput` if `values.len() != grid.width * grid.height`; otherwise the file's I/O errors.
pub fn write_pgm(path: impl AsRef<Path>, grid: &Grid, values: &[f32]) -> std::io::Result<()> {
    if values.len() != grid.width * grid.height {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{} values for a {}x{} grid",
                values.len(),
                grid.width,
                grid.height
            ),
        ));
    }
    let mut bytes = format!("P5\n{} {}\n255\n", grid.width, grid.height).into_bytes();
    bytes.extend(to_gray8(values));
    let mut file = std::fs::File::create(path)?;
    file.write_all(&bytes)?;
    file.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
        Polygon::rectangle(DVec2::new(x0, y0), DVec2::new(x1, y1)).unwrap()
    }

    /// Boundary [0,10]², one obstacle [2,4]×[6,8].
    fn small_map() -> StaticMap {
        StaticMap {
            name: "small".into(),
            boundary: rect(0.0, 0.0, 10.0, 10.0),
            obstacles: vec![rect(2.0, 6.0, 4.0, 8.0)],
        }
    }

    fn one_metre_grid() -> Grid {
        Grid::new(DVec2::ZERO, 1.0, 10, 10)
    }

    #[test]
    fn obstacle_pixels_are_occupied_and_the_rest_free() {
        let g = one_metre_grid();
        let r = rasterise(&small_map(), &g);
        assert_eq!(r.len(), 100);
        assert_eq!(g.pixel_centre(2, 2), DVec2::new(2.5, 7.5));
        assert_eq!(r[2 * 10 + 2], 0.0);
        assert_eq!(r[0], 1.0);
        assert_eq!(r.iter().filter(|v| **v == 0.0).count(), 4);
        // The obstacle spans columns 2-3 and rows 2-3 (y 6..8 counted from the top).
        for (c, row) in [(2, 2), (3, 2), (2, 3), (3, 3)] {
            assert_eq!(r[row * 10 + c], 0.0, "pixel ({c}, {row})");
        }
    }

    #[test]
    fn world_and_pixel_corners() {
        let g = one_metre_grid();
        assert_eq!(g.world_to_pixel(DVec2::new(0.0, 10.0)), DVec2::ZERO);
        assert_eq!(
            g.world_to_pixel(DVec2::new(10.0, 0.0)),
            DVec2::new(10.0, 10.0)
        );
        assert_eq!(
            g.pixel_to_world(DVec2::new(10.0, 10.0)),
            DVec2::new(10.0, 0.0)
        );
        assert_eq!(g.max(), DVec2::new(10.0, 10.0));
    }

    #[test]
    fn centred_grid_corner() {
        let g = Grid::centred(DVec2::new(1.0, 2.0), 0.2, 64, 64);
        assert!((g.min - DVec2::new(1.0 - 6.4, 2.0 - 6.4)).length() < 1e-12);
        assert!((g.max() - DVec2::new(1.0 + 6.4, 2.0 + 6.4)).length() < 1e-12);
    }

    #[test]
    fn cell_of_uses_half_open_pixels() {
        let g = one_metre_grid();
        assert_eq!(g.cell_of(DVec2::new(0.0, 10.0)), Some((0, 0)));
        assert_eq!(g.cell_of(DVec2::new(2.5, 7.5)), Some((2, 2)));
        assert_eq!(g.cell_of(DVec2::new(9.99, 0.01)), Some((9, 9)));
        // The right and bottom outer edges belong to no pixel.
        assert_eq!(g.cell_of(DVec2::new(10.0, 5.0)), None);
        assert_eq!(g.cell_of(DVec2::new(5.0, 0.0)), None);
        assert_eq!(g.cell_of(DVec2::new(-0.01, 5.0)), None);
        assert_eq!(g.cell_of(DVec2::new(f64::NAN, 5.0)), None);
    }

    #[test]
    fn outside_the_boundary_is_occupied() {
        // Shifted half out of the map to the left: columns 0-4 see x < 0.
        let g = Grid::new(DVec2::new(-5.0, 0.0), 1.0, 10, 10);
        let r = rasterise(&small_map(), &g);
        for row in 0..10 {
            for c in 0..10 {
                let expected = if small_map().is_free(g.pixel_centre(c, row)) {
                    1.0
                } else {
                    0.0
                };
                assert_eq!(r[row * 10 + c], expected, "pixel ({c}, {row})");
            }
            assert_eq!(r[row * 10 + 4], 0.0);
            assert_eq!(r[row * 10 + 5], 1.0);
        }
    }

    #[test]
    fn a_grid_beyond_the_map_is_all_occupied() {
        let g = Grid::new(DVec2::new(50.0, 50.0), 0.5, 8, 4);
        assert!(rasterise(&small_map(), &g).iter().all(|v| *v == 0.0));
    }

    #[test]
    fn centres_on_an_outline_count_as_on_the_polygon() {
        // Centres at whole metres: every obstacle and boundary edge passes through a row or
        // column of centres. The closed obstacle takes 3 x 3 pixels, the closed boundary keeps
        // its edge pixels free.
        let g = Grid::new(DVec2::splat(-0.5), 1.0, 11, 11);
        let r = rasterise(&small_map(), &g);
        let occupied: Vec<(usize, usize)> = (0..11)
            .flat_map(|row| (0..11).map(move |c| (c, row)))
            .filter(|(c, row)| r[row * 11 + c] == 0.0)
            .collect();
        let expected: Vec<(usize, usize)> = (2..5)
            .flat_map(|row| (2..5).map(move |c| (c, row)))
            .collect();
        assert_eq!(occupied, expected);
    }

    #[test]
    fn diagonal_ties_are_occupied() {
        // Lower-right triangle y <= x; centres (c + 0.5, 9.5 - r) lie on y = x when c + r = 9.
        let tri = Polygon::new(&[
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 10.0),
            DVec2::new(10.0, 0.0),
        ])
        .unwrap();
        let map = StaticMap {
            name: "tri".into(),
            boundary: rect(0.0, 0.0, 10.0, 10.0),
            obstacles: vec![tri],
        };
        let r = rasterise(&map, &one_metre_grid());
        for row in 0..10 {
            for c in 0..10 {
                let expected = if c + row >= 9 { 0.0 } else { 1.0 };
                assert_eq!(r[row * 10 + c], expected, "pixel ({c}, {row})");
            }
        }
        assert_eq!(r.iter().filter(|v| **v == 0.0).count(), 55);
    }

    #[test]
    fn covering_ignores_float_noise() {
        let map = StaticMap {
            name: "h".into(),
            boundary: rect(-18.0, -8.0, -1.95, 8.05),
            obstacles: vec![],
        };
        let g = Grid::covering(&map, 0.05);
        assert_eq!((g.width, g.height), (321, 321));
        assert_eq!(g.min, DVec2::new(-18.0, -8.0));
        let g = Grid::covering(&small_map(), 0.3);
        assert_eq!((g.width, g.height), (34, 34));
    }

    #[test]
    fn rasterise_into_matches_rasterise() {
        let g = Grid::centred(DVec2::new(3.0, 7.0), 0.1, 37, 23);
        let mut buf = vec![0.5; 37 * 23];
        rasterise_into(&small_map(), &g, &mut buf);
        assert_eq!(buf, rasterise(&small_map(), &g));
    }

    #[test]
    #[should_panic(expected = "raster buffer holds")]
    fn rasterise_into_refuses_a_wrong_buffer() {
        rasterise_into(&small_map(), &one_metre_grid(), &mut [0.0; 99]);
    }

    #[test]
    fn gray8_and_pgm() {
        assert_eq!(
            to_gray8(&[0.0, 1.0, 0.5, -3.0, 7.0, f32::NAN]),
            vec![0, 255, 128, 0, 255, 0]
        );
        let g = Grid::new(DVec2::ZERO, 1.0, 3, 2);
        let path =
            std::env::temp_dir().join(format!("fonav-raster-test-{}.pgm", std::process::id()));
        write_pgm(&path, &g, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0]).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(bytes, b"P5\n3 2\n255\n\xff\x00\xff\x00\xff\x00");
        assert_eq!(
            write_pgm(&path, &g, &[1.0]).unwrap_err().kind(),
            std::io::ErrorKind::InvalidInput
        );
    }
}
