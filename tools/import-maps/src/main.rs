//! `fonav-import-maps`: converts the authors' published map facts into fonav's own map files
//! (`sim/maps/*.toml`, world metres).
//!
//! The authors' raw JSON files may not be copied into the repository, so the repository holds
//! only what this tool derives from them. Every run re-checks the result (polygon sanity, the
//! documented counts, agreement with the authors' own metre-unit copies where those exist, and
//! that the written TOML parses back to exactly what was meant) before anything is written.

mod checks;
mod render;

use checks::*;
use clap::Parser;
use render::*;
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
