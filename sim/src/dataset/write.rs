//! fonav's dataset files: per-trajectory CSVs, the paper's sample table and a JSON manifest.

use super::rules::generation_parameters;
use super::{DatasetSpec, FUTURE, PAST, Sample, TS, Trajectory};
use serde::Serialize;
use serde_json::json;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::Path;

/// What [`write_dataset`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct DatasetSummary {
    /// Trajectory files written.
    pub trajectories: usize,
    /// Rows of `samples.csv` (without the header).
    pub samples: usize,
    /// Position rows over all trajectory files (without headers), the authors' "rows".
    pub rows: usize,
}

/// One-line description of the files, kept in `dataset.json` so the data explain themselves.
const COLUMNS: &str = "trajectories/<id>.csv: t,id,index,x,y with t the tick within the \
    trajectory; samples.csv: p0..p4 = \"x_y_t\" (5 positions oldest first, p4 = now, t = their \
    tick), t = tick of p4, id, index (start node or crossroad track 0 forward / 1 left / \
    2 right), T1..T20 = \"x_y\" (the positions 1..20 ticks after p4); world metres, ts 0.2 s";

/// Writes a dataset under `dir` (created if missing) in world metres:
/// `trajectories/<id>.csv`, `samples.csv` (the paper's `p0..p4,t,id,index,T1..T20` columns)
/// and `dataset.json` (spec, counts, units, generation parameters).
///
/// It takes the spec because the manifest records the scene, seed and parameters, which the
/// trajectories alone do not carry. Numbers are written with Rust's shortest round-trip
/// formatting, so reading them back is lossless.
pub fn write_dataset(
    dir: &Path,
    spec: &DatasetSpec,
    trajs: &[Trajectory],
    samples: &[Sample],
) -> std::io::Result<DatasetSummary> {
    let traj_dir = dir.join("trajectories");
    fs::create_dir_all(&traj_dir)?;
    let mut rows = 0;
    for traj in trajs {
        let mut w = BufWriter::new(File::create(traj_dir.join(format!("{}.csv", traj.id)))?);
        writeln!(w, "t,id,index,x,y")?;
        for (t, p) in traj.positions.iter().enumerate() {
            writeln!(w, "{t},{},{},{},{}", traj.id, traj.index, p.x, p.y)?;
        }
        w.flush()?;
        rows += traj.positions.len();
    }

    let mut w = BufWriter::new(File::create(dir.join("samples.csv"))?);
    let header: Vec<String> = (0..=PAST)
        .map(|k| format!("p{k}"))
        .chain(["t", "id", "index"].map(String::from))
        .chain((1..=FUTURE).map(|k| format!("T{k}")))
        .collect();
    writeln!(w, "{}", header.join(","))?;
    for s in samples {
        let first_tick = s.t - PAST;
        for (k, p) in s.past.iter().enumerate() {
            write!(w, "{}_{}_{},", p.x, p.y, first_tick + k)?;
        }
        write!(w, "{},{},{}", s.t, s.id, s.index)?;
        for p in &s.future {
            write!(w, ",{}_{}", p.x, p.y)?;
        }
        writeln!(w)?;
    }
    w.flush()?;

    let summary = DatasetSummary {
        trajectories: trajs.len(),
        samples: samples.len(),
        rows,
    };
    let manifest = json!({
        "scene": spec.scene,
        "seed": spec.seed,
        "trajectories_requested": spec.trajectories,
        "keep_probability": spec.keep_probability,
        "counts": summary,
        "units": "m",
        "ts": TS,
        "generation": generation_parameters(spec.scene),
        "columns": COLUMNS,
    });
    let text = serde_json::to_string_pretty(&manifest).map_err(std::io::Error::other)?;
    fs::write(dir.join("dataset.json"), text + "\n")?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Scene, generate, samples};
    use glam::DVec2;

    fn parse_xy(field: &str) -> DVec2 {
        let v: Vec<f64> = field.split('_').map(|x| x.parse().unwrap()).collect();
        DVec2::new(v[0], v[1])
    }

    #[test]
    fn files_round_trip_losslessly() {
        let spec = DatasetSpec {
            trajectories: Some(3),
            ..DatasetSpec::paper(Scene::Hospital, 8)
        };
        let trajs = generate(&spec).unwrap();
        let samples = samples(&trajs, spec.keep_probability, spec.seed);
        let dir = std::env::temp_dir().join(format!("fonav-dataset-test-{}", std::process::id()));
        let summary = write_dataset(&dir, &spec, &trajs, &samples).unwrap();
        let rows: usize = trajs.iter().map(|t| t.positions.len()).sum();
        assert_eq!(
            summary,
            DatasetSummary {
                trajectories: 3,
                samples: samples.len(),
                rows
            }
        );

        let text = fs::read_to_string(
            dir.join("trajectories")
                .join(format!("{}.csv", trajs[1].id)),
        )
        .unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("t,id,index,x,y"));
        for (t, line) in lines.enumerate() {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(
                f[..3],
                [
                    t.to_string(),
                    trajs[1].id.to_string(),
                    trajs[1].index.to_string()
                ]
            );
            let p = DVec2::new(f[3].parse().unwrap(), f[4].parse().unwrap());
            assert_eq!(p, trajs[1].positions[t], "bit-exact");
        }

        let text = fs::read_to_string(dir.join("samples.csv")).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        assert!(header.starts_with("p0,p1,p2,p3,p4,t,id,index,T1,T2,"));
        assert!(header.ends_with(",T19,T20"));
        let first: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(first.len(), 5 + 3 + 20);
        let s = &samples[0];
        let p0: Vec<&str> = first[0].split('_').collect();
        assert_eq!(p0[2], (s.t - 4).to_string(), "p0 carries its own tick");
        assert_eq!(parse_xy(first[0]), s.past[0]);
        assert_eq!(parse_xy(first[4]), s.past[4]);
        assert_eq!(
            first[5..8],
            [s.t.to_string(), s.id.to_string(), s.index.to_string()]
        );
        assert_eq!(parse_xy(first[27]), s.future[19]);
        assert_eq!(lines.count(), samples.len() - 1);

        let manifest: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(dir.join("dataset.json")).unwrap()).unwrap();
        assert_eq!(manifest["scene"], "hospital");
        assert_eq!(manifest["units"], "m");
        assert_eq!(manifest["counts"]["rows"], rows);
        assert_eq!(manifest["generation"]["per_start_node"], 30);
        fs::remove_dir_all(&dir).unwrap();
    }
}
