//! `fonav-import-maps`: converts the authors' published map facts into fonav's own map files
//! (`sim/maps/*.toml`, world metres).
//!
//! The authors' raw JSON files may not be copied into the repository, so the repository holds
//! only what this tool derives from them. Every run re-checks the result (polygon sanity, the
//! documented counts, agreement with the authors' own metre-unit copies where those exist, and
//! that the written TOML parses back to exactly what was meant) before anything is written.

use clap::Parser;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Command line.
#[derive(Debug, Parser)]
#[command(
    name = "fonav-import-maps",
    about = "Writes fonav's warehouse, hospital and crossroad map files (world metres) from the authors' published maps"
)]
struct Cli {
    /// The reference folder that holds `data/warehouse`, `data/hospital` and `data/warehouse-ros2`.
    #[arg(long, default_value = "../shared/reference")]
    reference: PathBuf,
    /// Where to write `warehouse.toml`, `hospital.toml` and `crossroad.toml`.
    #[arg(long, default_value = "sim/maps")]
    out: PathBuf,
}

/// A failed step: which file, and what was wrong, printed as one line.
#[derive(Debug)]
struct Failure {
    file: String,
    what: String,
}

impl Failure {
    fn new(file: impl fmt::Display, what: impl fmt::Display) -> Self {
        Self {
            file: file.to_string(),
            what: what.to_string(),
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Parser messages can span lines; the brief is one line per failure.
        let what = self.what.split_whitespace().collect::<Vec<_>>().join(" ");
        write!(f, "{}: {}", self.file, what)
    }
}

type Result<T> = std::result::Result<T, Failure>;

// ---------------------------------------------------------------------------------------------
// The authors' JSON layouts.

/// `map.json`: a boundary ring and a list of obstacle rings.
#[derive(Debug, Deserialize)]
struct JsonMap {
    boundary_coords: Vec<[f64; 2]>,
    obstacle_list: Vec<Vec<[f64; 2]>>,
}

/// `graph.json`: node id → position, and undirected edges.
#[derive(Debug, Deserialize)]
struct JsonGraph {
    node_dict: BTreeMap<String, [f64; 2]>,
    edge_list: Vec<[JsonId; 2]>,
}

/// The pixel graphs write edge ends as integers, the ROS 2 copies as strings.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum JsonId {
    Int(u64),
    Text(String),
}

impl JsonId {
    fn to_u32(&self) -> Option<u32> {
        match self {
            Self::Int(i) => u32::try_from(*i).ok(),
            Self::Text(s) => s.trim().parse().ok(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// fonav's map format. A private copy of `fonav_sim::map::MapFile` so that this tool never has to
// build the simulator; parsing the output back into it catches format drift.

/// One fonav map file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    name: String,
    resolution_m_px: f64,
    boundary: Vec<[f64; 2]>,
    obstacles: Vec<Vec<[f64; 2]>>,
    graph: GraphSpec,
}

/// The route graph of a map file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct GraphSpec {
    nodes: BTreeMap<String, [f64; 2]>,
    edges: Vec<[u32; 2]>,
}

/// A map ready to be written, with the lines that explain where it came from.
struct Output {
    map: MapFile,
    source_lines: Vec<String>,
}

// ---------------------------------------------------------------------------------------------
// Pixel → world.

/// The authors' `ScaleOffsetReverseTransform` (AUTHORS_IMPLEMENTATION.md §1.2): flip the image
/// row axis, scale to metres, then shift to the map's lower-left corner.
#[derive(Debug, Clone, Copy)]
struct PixelToWorld {
    scale: f64,
    corner: [f64; 2],
    y_max: f64,
}

impl PixelToWorld {
    fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            clean(self.scale * p[0] + self.corner[0]),
            clean(self.scale * (self.y_max - p[1]) + self.corner[1]),
        ]
    }
}

/// Rounds to 1e-9 m so that float noise from the scaling (…9999999) does not reach the files;
/// adding 0.0 turns a −0.0 into 0.0.
fn clean(v: f64) -> f64 {
    (v * 1e9).round() / 1e9 + 0.0
}

// ---------------------------------------------------------------------------------------------

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fonav-import-maps: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> Result<()> {
    let data = cli.reference.join("data");
    let outputs = [warehouse(&data)?, hospital(&data)?, crossroad()?];
    // Everything is checked before anything is written, so a failure never leaves a mixed set.
    let mut texts = Vec::new();
    for out in &outputs {
        let path = cli.out.join(format!("{}.toml", out.map.name));
        let text = render(out);
        verify_round_trip(&path, &text, &out.map)?;
        texts.push((path, text));
    }
    std::fs::create_dir_all(&cli.out)
        .map_err(|e| Failure::new(cli.out.display(), format!("cannot create folder: {e}")))?;
    for ((path, text), out) in texts.iter().zip(&outputs) {
        std::fs::write(path, text)
            .map_err(|e| Failure::new(path.display(), format!("cannot write: {e}")))?;
        let m = &out.map;
        println!(
            "wrote {}: {} obstacles, {} nodes, {} edges, {} m/px",
            path.display(),
            m.obstacles.len(),
            m.graph.nodes.len(),
            m.graph.edges.len(),
            m.resolution_m_px
        );
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The three maps.

fn warehouse(data: &Path) -> Result<Output> {
    let map_path = data.join("warehouse/map.json");
    let graph_path = data.join("warehouse/graph.json");
    let tf = PixelToWorld {
        scale: 0.1,
        corner: [-15.0, -15.0],
        y_max: 293.0,
    };
    let map = convert("warehouse", 0.1, &map_path, &graph_path, tf)?;
    expect_counts(&map_path, &graph_path, &map, 55, 32, 55)?;
    check_sane(map_path.display(), &map)?;

    // The ROS 2 package ships the same map in metres; matching it confirms the transform.
    let ros_map = data.join("warehouse-ros2/warehouse_map_world.json");
    if ros_map.exists() {
        let theirs: JsonMap = read_json(&ros_map)?;
        println!("{}", compare_with_metre_map(&ros_map, &map, &theirs, true)?);
    } else {
        println!(
            "warehouse: {} not found, cross-check skipped",
            ros_map.display()
        );
    }
    let ros_graph = data.join("warehouse-ros2/warehouse_graph_world.json");
    if ros_graph.exists() {
        let theirs: JsonGraph = read_json(&ros_graph)?;
        println!("{}", compare_with_metre_graph(&ros_graph, &map, &theirs)?);
    }

    Ok(Output {
        map,
        source_lines: vec![
            "Source: the authors' warehouse map.json + graph.json (image pixels at 0.1 m/px, 330 x 293 px),".into(),
            "  AUTHORS_IMPLEMENTATION.md §1.1-1.3, converted with x = 0.1*px - 15, y = 0.1*(293 - py) - 15.".into(),
            "All 55 obstacles are kept, including the 2 x 1 px one at (6.45, 11.75) that [EBM2] deletes.".into(),
            "Equals the authors' ROS 2 world-frame copy except obstacles[16] (the rotated quad), which that".into(),
            "  copy rounds to 0.01 m; the pixel values are kept here.".into(),
        ],
    })
}

fn hospital(data: &Path) -> Result<Output> {
    let map_path = data.join("hospital/map.json");
    let graph_path = data.join("hospital/graph.json");
    let tf = PixelToWorld {
        scale: 0.05,
        corner: [-18.0, -8.0],
        y_max: 321.0,
    };
    let map = convert("hospital", 0.05, &map_path, &graph_path, tf)?;
    expect_counts(&map_path, &graph_path, &map, 8, 22, 27)?;
    check_sane(map_path.display(), &map)?;

    // The metre copies are not authoritative (the pixel map is what the authors' simulator
    // loads), so differences in the map are reported, while the graph must agree.
    let real_map = data.join("hospital/map_real.json");
    if real_map.exists() {
        let theirs: JsonMap = read_json(&real_map)?;
        println!(
            "{}",
            compare_with_metre_map(&real_map, &map, &theirs, false)?
        );
    }
    let real_graph = data.join("hospital/graph_real.json");
    if real_graph.exists() {
        let theirs: JsonGraph = read_json(&real_graph)?;
        println!("{}", compare_with_metre_graph(&real_graph, &map, &theirs)?);
    }

    Ok(Output {
        map,
        source_lines: vec![
            "Source: the authors' hospital (\"zospital\") map.json + graph.json (image pixels at 0.05 m/px,".into(),
            "  321 x 321 px), AUTHORS_IMPLEMENTATION.md §1.6, converted with x = 0.05*px - 18, y = 0.05*(321 - py) - 8.".into(),
            "The boundary is the full image, [-18, -1.95] x [-8, 8.05]; the authors' map_real.json says".into(),
            "  [-18, -2] x [-8, 8]. obstacles[6] and [7] follow map.json (y edges -1.2 and -2.2), where".into(),
            "  map_real.json has -1.3 and -2.05.".into(),
        ],
    })
}

fn crossroad() -> Result<Output> {
    let origin = "crossroad (built in)";
    let square = |x0: f64, y0: f64, x1: f64, y1: f64| vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    let nodes: BTreeMap<String, [f64; 2]> = [
        ("1", [5.0, 0.0]),  // start
        ("2", [5.0, 5.0]),  // turn
        ("3", [5.0, 10.0]), // forward end
        ("4", [0.0, 5.0]),  // left end
        ("5", [10.0, 5.0]), // right end (the authors draw its y from U(3, 7); 5 is the middle)
    ]
    .into_iter()
    .map(|(k, p)| (k.to_string(), p))
    .collect();
    let map = MapFile {
        name: "crossroad".into(),
        // The authors render SCUD on a 400 x 400 px figure of the 10 m square.
        resolution_m_px: 0.025,
        boundary: square(0.0, 0.0, 10.0, 10.0),
        obstacles: vec![
            square(0.0, 0.0, 4.0, 4.0),
            square(0.0, 6.0, 4.0, 10.0),
            vec![[6.0, 6.0], [6.0, 10.0], [10.0, 10.0]],
            vec![[6.0, 0.0], [6.0, 4.0], [10.0, 0.0]],
        ],
        graph: GraphSpec {
            nodes,
            edges: vec![[1, 2], [2, 3], [2, 4], [2, 5]],
        },
    };
    check_sane(origin, &map)?;
    let (lo, hi) = ring_bounds(&map.boundary);
    if lo != [0.0, 0.0] || hi != [10.0, 10.0] {
        return Err(Failure::new(
            origin,
            "the boundary must be the 10 m x 10 m square [0, 10]^2",
        ));
    }
    if map.obstacles.len() != 4 || map.graph.nodes.len() != 5 || map.graph.edges.len() != 4 {
        return Err(Failure::new(
            origin,
            "expected 4 obstacles, 5 nodes and 4 edges",
        ));
    }
    Ok(Output {
        map,
        source_lines: vec![
            "Source: no file; the crossroad (SCUD, [MSC] sid_object_v2 case 5) facts in".into(),
            "  AUTHORS_IMPLEMENTATION.md §6.6: a 10 m x 10 m area, squares [0,4]^2 and [0,4]x[6,10], triangles".into(),
            "  (6,6),(6,10),(10,10) and (6,0),(6,4),(10,0); path start (5,0) -> turn (5,5) -> forward (5,10),".into(),
            "  left (0,5) or right (10,5). Resolution 0.025 m/px = the authors' 400 x 400 px rendering.".into(),
        ],
    })
}

// ---------------------------------------------------------------------------------------------
// Conversion and checks.

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::new(path.display(), format!("cannot read: {e}")))?;
    serde_json::from_str(&text)
        .map_err(|e| Failure::new(path.display(), format!("unexpected JSON layout: {e}")))
}

fn convert(
    name: &str,
    resolution: f64,
    map_path: &Path,
    graph_path: &Path,
    tf: PixelToWorld,
) -> Result<MapFile> {
    let map: JsonMap = read_json(map_path)?;
    let graph: JsonGraph = read_json(graph_path)?;
    let mut nodes = BTreeMap::new();
    for (id, p) in &graph.node_dict {
        let n: u32 = id.trim().parse().map_err(|_| {
            Failure::new(
                graph_path.display(),
                format!("node id \"{id}\" is not an unsigned integer"),
            )
        })?;
        nodes.insert(n.to_string(), tf.apply(*p));
    }
    let edges = graph_edges(graph_path, &graph)?;
    Ok(MapFile {
        name: name.into(),
        resolution_m_px: resolution,
        boundary: convert_ring(&map.boundary_coords, tf),
        obstacles: map
            .obstacle_list
            .iter()
            .map(|o| convert_ring(o, tf))
            .collect(),
        graph: GraphSpec { nodes, edges },
    })
}

fn convert_ring(ring: &[[f64; 2]], tf: PixelToWorld) -> Vec<[f64; 2]> {
    ring.iter().map(|p| tf.apply(*p)).collect()
}

fn graph_edges(path: &Path, graph: &JsonGraph) -> Result<Vec<[u32; 2]>> {
    graph
        .edge_list
        .iter()
        .enumerate()
        .map(|(i, [a, b])| match (a.to_u32(), b.to_u32()) {
            (Some(a), Some(b)) => Ok([a, b]),
            _ => Err(Failure::new(
                path.display(),
                format!("edge_list[{i}] has a node id that is not an unsigned integer"),
            )),
        })
        .collect()
}

fn expect_counts(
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
fn check_sane(origin: impl fmt::Display, map: &MapFile) -> Result<()> {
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

fn check_ring(origin: &impl fmt::Display, part: &str, ring: &[[f64; 2]]) -> Result<()> {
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

fn ring_bounds(ring: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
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
enum Agreement {
    Within1e6,
    /// Equal once ours is rounded to 0.01 m, the precision the ROS 2 copy stores for the one
    /// non-axis-aligned warehouse obstacle.
    RoundedTo1cm,
    Differs,
}

fn agreement(ours: [f64; 2], theirs: [f64; 2]) -> Agreement {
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

fn ring_agreement(ours: &[[f64; 2]], theirs: &[[f64; 2]]) -> Agreement {
    if ours.len() != theirs.len() {
        return Agreement::Differs;
    }
    ours.iter()
        .zip(theirs)
        .map(|(a, b)| agreement(*a, *b))
        .fold(Agreement::Within1e6, |w, a| if a > w { a } else { w })
}

fn max_difference(ours: &[[f64; 2]], theirs: &[[f64; 2]]) -> f64 {
    ours.iter()
        .zip(theirs)
        .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
        .fold(0.0, f64::max)
}

/// Compares with a metre-unit copy of the same map. With `strict`, anything beyond a 1e-6 match
/// (or a 0.01 m rounding of ours) is an error; otherwise differences are reported.
fn compare_with_metre_map(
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

fn compare_with_metre_graph(path: &Path, ours: &MapFile, theirs: &JsonGraph) -> Result<String> {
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

/// Shortest text that reads back as the same f64, always with a decimal point so TOML sees a
/// float ("-4.0", not "-4").
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn point(p: [f64; 2]) -> String {
    format!("[{}, {}]", num(p[0]), num(p[1]))
}

fn ring(r: &[[f64; 2]]) -> String {
    format!(
        "[{}]",
        r.iter().map(|p| point(*p)).collect::<Vec<_>>().join(", ")
    )
}

/// Hand-formatted so that a reviewer can read a diff: one polygon, node or row of edges per line.
fn render(out: &Output) -> String {
    let m = &out.map;
    let mut s = String::new();
    let _ = writeln!(s, "# fonav map file: {}.", m.name);
    let _ = writeln!(
        s,
        "# Generated by `cargo run -p fonav-import-maps`. Do not edit by hand: change the tool and rerun it."
    );
    for line in &out.source_lines {
        let _ = writeln!(s, "# {line}");
    }
    let _ = writeln!(
        s,
        "# Units: world metres (x to the right, y up); resolution_m_px is the source raster's m per pixel."
    );
    let _ = writeln!(s);
    let _ = writeln!(s, "name = \"{}\"", m.name);
    let _ = writeln!(s, "resolution_m_px = {}", num(m.resolution_m_px));
    let _ = writeln!(s, "boundary = {}", ring(&m.boundary));
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "# {} convex obstacles, one ring per line.",
        m.obstacles.len()
    );
    let _ = writeln!(s, "obstacles = [");
    for o in &m.obstacles {
        let _ = writeln!(s, "    {},", ring(o));
    }
    let _ = writeln!(s, "]");
    let _ = writeln!(s);
    let _ = writeln!(s, "[graph]");
    let _ = writeln!(
        s,
        "# {} undirected edges between node ids.",
        m.graph.edges.len()
    );
    let _ = writeln!(s, "edges = [");
    for row in m.graph.edges.chunks(10) {
        let row: Vec<String> = row
            .iter()
            .map(|e| format!("[{}, {}]", e[0], e[1]))
            .collect();
        let _ = writeln!(s, "    {},", row.join(", "));
    }
    let _ = writeln!(s, "]");
    let _ = writeln!(s);
    let _ = writeln!(s, "# {} nodes: id = [x, y].", m.graph.nodes.len());
    let _ = writeln!(s, "[graph.nodes]");
    // Numeric order reads better than the map's string order ("1", "10", "11", ...).
    let mut nodes: Vec<(u32, &[f64; 2])> = m
        .graph
        .nodes
        .iter()
        .filter_map(|(k, p)| k.parse().ok().map(|n| (n, p)))
        .collect();
    nodes.sort_unstable_by_key(|(n, _)| *n);
    for (n, p) in nodes {
        let _ = writeln!(s, "\"{n}\" = {}", point(*p));
    }
    s
}

fn verify_round_trip(path: &Path, text: &str, expected: &MapFile) -> Result<()> {
    let back: MapFile = toml::from_str(text).map_err(|e| {
        Failure::new(
            path.display(),
            format!("the generated text does not parse back: {}", e.message()),
        )
    })?;
    if &back != expected {
        return Err(Failure::new(
            path.display(),
            "the generated text parses back to a different map",
        ));
    }
    Ok(())
}
