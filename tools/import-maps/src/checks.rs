//! Sanity checks of the converted maps and their agreement with the authors' metre copies.

use super::*;

pub(crate) fn expect_counts(
    map_path: &Path,
    graph_path: &Path,
    map: &MapFile,
    obstacles: usize,
    nodes: usize,
    edges: usize,
) -> Result<()> {
    if map.obstacles.len() != obstacles {
        return Err(Failure::new(
            map_path.display(),
            format!(
                "expected {obstacles} obstacles, found {}",
                map.obstacles.len()
            ),
        ));
    }
    if map.graph.nodes.len() != nodes || map.graph.edges.len() != edges {
        return Err(Failure::new(
            graph_path.display(),
            format!(
                "expected {nodes} nodes and {edges} edges, found {} and {}",
                map.graph.nodes.len(),
                map.graph.edges.len()
            ),
        ));
    }
    Ok(())
}

/// The simulator refuses maps whose rings are not convex, finite polygons, and graphs whose
/// edges name missing nodes; failing here names the source file instead.
pub(crate) fn check_sane(origin: impl fmt::Display, map: &MapFile) -> Result<()> {
    check_ring(&origin, "boundary", &map.boundary)?;
    for (i, o) in map.obstacles.iter().enumerate() {
        check_ring(&origin, &format!("obstacles[{i}]"), o)?;
    }
    let (lo, hi) = ring_bounds(&map.boundary);
    for (id, p) in &map.graph.nodes {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(Failure::new(
                &origin,
                format!("graph node {id} is not finite"),
            ));
        }
        if p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] {
            return Err(Failure::new(
                &origin,
                format!(
                    "graph node {id} ({}, {}) lies outside the boundary",
                    p[0], p[1]
                ),
            ));
        }
    }
    for (i, [a, b]) in map.graph.edges.iter().enumerate() {
        for n in [a, b] {
            if !map.graph.nodes.contains_key(&n.to_string()) {
                return Err(Failure::new(
                    &origin,
                    format!("graph edge {i} names node {n}, which does not exist"),
                ));
            }
        }
    }
    Ok(())
}

pub(crate) fn check_ring(origin: &impl fmt::Display, part: &str, ring: &[[f64; 2]]) -> Result<()> {
    if ring.len() < 3 {
        return Err(Failure::new(
            origin,
            format!("{part} has {} vertices, needs at least 3", ring.len()),
        ));
    }
    if let Some(i) = ring
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(Failure::new(
            origin,
            format!("{part} vertex {i} is not finite"),
        ));
    }
    let n = ring.len();
    let cross = |i: usize| {
        let (a, b, c) = (ring[i], ring[(i + 1) % n], ring[(i + 2) % n]);
        (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
    };
    let area2: f64 = (0..n)
        .map(|i| ring[i][0] * ring[(i + 1) % n][1] - ring[(i + 1) % n][0] * ring[i][1])
        .sum();
    if area2.abs() < 1e-12 {
        return Err(Failure::new(origin, format!("{part} has no area")));
    }
    // Convex = every turn goes the way the ring winds (collinear turns allowed).
    if (0..n).any(|i| cross(i) * area2.signum() < -1e-12) {
        return Err(Failure::new(origin, format!("{part} is not convex")));
    }
    Ok(())
}

pub(crate) fn ring_bounds(ring: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    ring.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// How one of our values relates to the authors' metre copy.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub(crate) enum Agreement {
    Within1e6,
    /// Equal once ours is rounded to 0.01 m, the precision the ROS 2 copy stores for the one
    /// non-axis-aligned warehouse obstacle.
    RoundedTo1cm,
    Differs,
}

pub(crate) fn agreement(ours: [f64; 2], theirs: [f64; 2]) -> Agreement {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6;
    let cm = |a: f64| (a * 100.0).round() / 100.0;
    if close(ours[0], theirs[0]) && close(ours[1], theirs[1]) {
        Agreement::Within1e6
    } else if close(cm(ours[0]), theirs[0]) && close(cm(ours[1]), theirs[1]) {
        Agreement::RoundedTo1cm
    } else {
        Agreement::Differs
    }
}

pub(crate) fn ring_agreement(ours: &[[f64; 2]], theirs: &[[f64; 2]]) -> Agreement {
    if ours.len() != theirs.len() {
        return Agreement::Differs;
    }
    ours.iter()
        .zip(theirs)
        .map(|(a, b)| agreement(*a, *b))
        .fold(Agreement::Within1e6, |w, a| if a > w { a } else { w })
}

pub(crate) fn max_difference(ours: &[[f64; 2]], theirs: &[[f64; 2]]) -> f64 {
    ours.iter()
        .zip(theirs)
        .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
        .fold(0.0, f64::max)
}

/// Compares with a metre-unit copy of the same map. With `strict`, anything beyond a 1e-6 match
/// (or a 0.01 m rounding of ours) is an error; otherwise differences are reported.
pub(crate) fn compare_with_metre_map(
    path: &Path,
    ours: &MapFile,
    theirs: &JsonMap,
    strict: bool,
) -> Result<String> {
    let file = path.display();
    if theirs.obstacle_list.len() != ours.obstacles.len() {
        return Err(Failure::new(
            &file,
            format!(
                "has {} obstacles, the pixel map {}",
                theirs.obstacle_list.len(),
                ours.obstacles.len()
            ),
        ));
    }
    let mut parts = vec![(
        "boundary".to_string(),
        &ours.boundary,
        &theirs.boundary_coords,
    )];
    for (i, (a, b)) in ours.obstacles.iter().zip(&theirs.obstacle_list).enumerate() {
        parts.push((format!("obstacles[{i}]"), a, b));
    }
    let mut rounded = Vec::new();
    let mut differ = Vec::new();
    for (part, a, b) in &parts {
        match ring_agreement(a, b) {
            Agreement::Within1e6 => {}
            Agreement::RoundedTo1cm => rounded.push(format!(
                "{part} (max difference {:.4} m)",
                max_difference(a, b)
            )),
            Agreement::Differs => differ.push(format!(
                "{part} (max difference {:.4} m)",
                max_difference(a, b)
            )),
        }
    }
    if strict && !differ.is_empty() {
        return Err(Failure::new(
            &file,
            format!(
                "does not match the converted pixel map within 1e-6: {}",
                differ.join(", ")
            ),
        ));
    }
    let mut line = format!(
        "{}: checked against {file}: {} of {} rings match within 1e-6",
        ours.name,
        parts.len() - rounded.len() - differ.len(),
        parts.len()
    );
    if !rounded.is_empty() {
        let _ = write!(
            line,
            "; matches that file's 0.01 m rounding: {}",
            rounded.join(", ")
        );
    }
    if !differ.is_empty() {
        let _ = write!(line, "; differs (pixel map kept): {}", differ.join(", "));
    }
    Ok(line)
}

pub(crate) fn compare_with_metre_graph(
    path: &Path,
    ours: &MapFile,
    theirs: &JsonGraph,
) -> Result<String> {
    let file = path.display();
    for (id, p) in &theirs.node_dict {
        let Some(q) = ours.graph.nodes.get(id.trim()) else {
            return Err(Failure::new(
                &file,
                format!("node {id} is not in the pixel graph"),
            ));
        };
        if agreement(*q, *p) != Agreement::Within1e6 {
            return Err(Failure::new(
                &file,
                format!(
                    "node {id} is at ({}, {}), the converted pixel graph has ({}, {})",
                    p[0], p[1], q[0], q[1]
                ),
            ));
        }
    }
    let undirected = |e: &[u32; 2]| if e[0] <= e[1] { *e } else { [e[1], e[0]] };
    let mut a: Vec<[u32; 2]> = ours.graph.edges.iter().map(undirected).collect();
    let mut b: Vec<[u32; 2]> = graph_edges(path, theirs)?.iter().map(undirected).collect();
    a.sort_unstable();
    b.sort_unstable();
    if theirs.node_dict.len() != ours.graph.nodes.len() || a != b {
        return Err(Failure::new(
            &file,
            "node or edge set differs from the pixel graph",
        ));
    }
    Ok(format!(
        "{}: graph matches {file} within 1e-6 ({} nodes, {} edges)",
        ours.name,
        ours.graph.nodes.len(),
        ours.graph.edges.len()
    ))
}

// ---------------------------------------------------------------------------------------------
// Output.
