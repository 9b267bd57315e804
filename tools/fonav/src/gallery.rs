//! The failure gallery (`fonav eval --suite NAME --gallery`): the worst failures of each family
//! re-run and drawn, one GIF each and one captioned contact sheet of their last frames.
//!
//! Episodes run in-process are deterministic for the same (scenario, config, agents, run, seed),
//! so re-running a failure here shows the very episode the evaluation scored. Frames are drawn
//! by [`render::draw_frame`], the drawing of `fonav render`; captions use the 8×8 bitmap glyphs
//! of `font8x8`, so nothing needs font files or a system font library.

use crate::error::CliError;
use crate::render::{self, Gif, Recording, Scene, Snapshot, Trails};
use fonav_harness::AgentSpec;
use fonav_rt_config::Config;
use fonav_sim::{Collision, Scenario};
use glam::DVec2;
use plotters::prelude::*;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

mod image;

use image::{Image, wrap};

/// One failed episode to show.
pub(crate) struct Failure<'a> {
    /// The scenario it ran.
    pub scenario: &'a Scenario,
    /// The configuration it ran under.
    pub config: &'a Config,
    /// The algorithms it ran.
    pub spec: &'a AgentSpec,
    /// Its run index within the evaluation.
    pub run: u32,
    /// The episode's own seed (`run_seed` already applied).
    pub seed: u64,
    /// File stem of its GIF, e.g. `crossing-warehouse-0017` (characters other than ASCII
    /// letters, digits, `-`, `_` and `.` become `_`; a repeated stem gets `-2`, `-3`…).
    pub slug: String,
    /// One or two short lines (`\n` breaks a line; long lines wrap, at most three are shown),
    /// e.g. `crossing 0017: at fault, robot 1.42 m/s -> person 1.10 m/s`.
    pub caption: String,
}

/// Re-runs each failure, writes `<dir>/<slug>.gif` (the whole episode, every 2nd tick, ending
/// on the contact or the time-out, which it holds for a moment) and one contact sheet
/// `<dir>/gallery.png` (one captioned cell per failure, 3 columns, each the last frame around the
/// robot involved); returns the files written, the GIFs in order and then the sheet. Creates
/// `dir` if needed; with no failures it writes nothing.
pub(crate) fn write_gallery(
    dir: &Path,
    failures: &[Failure<'_>],
) -> Result<Vec<PathBuf>, CliError> {
    Ok(build(dir, failures, GIF_EVERY)?.0)
}

/// Ticks per GIF frame.
const GIF_EVERY: u64 = 2;
/// GIF pixels per metre (`fonav render`'s default).
const GIF_SCALE: f64 = 16.0;
/// Seconds a GIF holds its last frame.
const GIF_HOLD_S: f64 = 1.5;
/// The world window of a cell, metres, centred on the robot involved.
const WINDOW_M: DVec2 = DVec2::new(12.0, 9.0);
/// Cell map pixels per metre.
const CELL_SCALE: f64 = 40.0;
/// Cell width, pixels (the sheet is `min(n, COLUMNS)` cells wide).
pub(crate) const CELL_W: u32 = (WINDOW_M.x * CELL_SCALE) as u32;
/// Height of a cell's map, pixels.
const MAP_H: u32 = (WINDOW_M.y * CELL_SCALE) as u32;
/// Glyph magnification of captions and the title (8×8 glyphs drawn 16×16).
const GLYPH_SCALE: u32 = 2;
/// Caption line pitch, pixels.
const LINE_H: u32 = 8 * GLYPH_SCALE + 4;
/// Caption lines a cell shows.
const CAPTION_LINES: usize = 3;
/// Padding around text, pixels.
const PAD: u32 = 6;
/// Height of a cell's caption band, below its map.
pub(crate) const CAPTION_H: u32 = CAPTION_LINES as u32 * LINE_H + 2 * PAD;
/// Cell height, pixels.
pub(crate) const CELL_H: u32 = MAP_H + CAPTION_H;
/// Height of the title band on top, pixels.
pub(crate) const TITLE_H: u32 = 8 * GLYPH_SCALE + 3 * PAD;
/// Cells per row.
pub(crate) const COLUMNS: usize = 3;
const TITLE: &str = "worst failures per family";
const INK: [u8; 3] = [20, 20, 20];
const GRID: [u8; 3] = [160, 160, 160];

/// The gallery with every `every`-th tick in its GIFs; also gives the sheet's pixels (tests).
fn build(
    dir: &Path,
    failures: &[Failure<'_>],
    every: u64,
) -> Result<(Vec<PathBuf>, Option<Image>), CliError> {
    if failures.is_empty() {
        return Ok((Vec::new(), None));
    }
    std::fs::create_dir_all(dir).map_err(CliError::io(format!("creating {}", dir.display())))?;
    let n = failures.len();
    let cols = n.min(COLUMNS);
    let rows = n.div_ceil(COLUMNS);
    let mut sheet = Image::new(
        cols as u32 * CELL_W,
        TITLE_H + rows as u32 * CELL_H,
        [255; 3],
    );
    sheet.text(
        PAD,
        (TITLE_H - 8 * GLYPH_SCALE) / 2,
        &format!("{TITLE} ({n})"),
        GLYPH_SCALE,
        INK,
    );
    let mut files = Vec::with_capacity(n + 1);
    let mut stems = BTreeSet::new();
    for (k, f) in failures.iter().enumerate() {
        let rec = render::record_episode(f.scenario, f.config, f.spec, f.run, f.seed, every)?;
        let scene = Scene {
            scenario: f.scenario,
            config: f.config,
            tasks: &rec.episode.tasks,
        };
        let path = dir.join(format!("{}.gif", unique_stem(&f.slug, &mut stems)));
        let frame_s = f.config.timing.tick_s.get() * every as f64;
        Gif {
            path: &path,
            scene,
            scale: GIF_SCALE,
            delay_ms: render::frame_delay_ms(f.config, every),
            contact: rec.episode.record.collision,
            hold_frames: (GIF_HOLD_S / frame_s).ceil() as usize,
        }
        .write(&rec.start(), &rec.frames)?;
        files.push(path);
        let (x, y) = (
            (k % COLUMNS) as u32 * CELL_W,
            TITLE_H + (k / COLUMNS) as u32 * CELL_H,
        );
        let cell = draw_cell(&scene, &rec, f.config)
            .map_err(|e| CliError::Run(format!("drawing the gallery cell of {}: {e}", f.slug)))?;
        sheet.blit(x, y, &cell);
        sheet.outline(x, y, CELL_W, MAP_H, GRID);
        for (l, line) in wrap(
            &f.caption,
            ((CELL_W - 2 * PAD) / (8 * GLYPH_SCALE)) as usize,
        )
        .iter()
        .enumerate()
        {
            sheet.text(
                x + PAD,
                y + MAP_H + PAD + l as u32 * LINE_H + 2,
                line,
                GLYPH_SCALE,
                INK,
            );
        }
    }
    let path = dir.join("gallery.png");
    sheet.save_png(&path)?;
    files.push(path);
    Ok((files, Some(sheet)))
}

/// A file stem made of safe characters, distinct from those in `taken`.
fn unique_stem(slug: &str, taken: &mut BTreeSet<String>) -> String {
    let clean: String = slug
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let clean = if clean.trim_matches('.').is_empty() {
        "failure".to_string()
    } else {
        clean
    };
    let mut stem = clean.clone();
    let mut k = 1;
    while !taken.insert(stem.clone()) {
        k += 1;
        stem = format!("{clean}-{k}");
    }
    stem
}

/// The robot a failure is about: the collision's robot, else robot 0.
fn involved_robot(contact: Option<Collision>) -> usize {
    match contact {
        Some(Collision::RobotRobot { a, .. }) => a as usize,
        Some(Collision::RobotStatic { robot } | Collision::RobotPerson { robot, .. }) => {
            robot as usize
        }
        None => 0,
    }
}

/// The last frame of a recording, cropped around the robot involved, with its time.
fn draw_cell(scene: &Scene<'_>, rec: &Recording, config: &Config) -> Result<Image, String> {
    let record = &rec.episode.record;
    let start = rec.start();
    let mut trails = Trails::new(&start);
    for snap in &rec.frames {
        trails.push(snap);
    }
    // An episode always runs a tick, but a frame-less one still draws its start.
    let first;
    let last = match rec.frames.last() {
        Some(s) => s,
        None => {
            first = Snapshot {
                tick: 0,
                speeds: vec![0.0; start.len()],
                decisions: Vec::new(),
                robots: start.clone(),
                people: Vec::new(),
                plans: Vec::new(),
                ellipses: Vec::new(),
            };
            &first
        }
    };
    let centre = last
        .robots
        .get(involved_robot(record.collision))
        .or(last.robots.first())
        .map_or_else(
            || {
                let (min, max) = scene.bounds();
                (min + max) / 2.0
            },
            |p| p.position(),
        );
    let window = (centre - WINDOW_M / 2.0, centre + WINDOW_M / 2.0);
    let mut cell = Image::new(CELL_W, MAP_H, [255; 3]);
    {
        let area = BitMapBackend::with_buffer(&mut cell.rgb, (CELL_W, MAP_H)).into_drawing_area();
        render::draw_frame(&area, scene, window, &trails, last, record.collision)
            .map_err(|e| format!("{e:?}"))?;
        area.present().map_err(|e| format!("{e:?}"))?;
    }
    let time = format!("t {:.1} s", last.tick as f64 * config.timing.tick_s.get());
    let w = time.chars().count() as u32 * 8 + 4;
    cell.fill_rect(2, 2, w, 12, [255; 3]);
    cell.text(4, 4, &time, 1, INK);
    Ok(cell)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_harness::{ConfigLayers, ControllerKind, PredictorKind};
    use fonav_sim::run_seed;

    /// A scratch directory of this test, emptied first.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("fonav-gallery-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    /// Width and height from a PNG's IHDR chunk.
    fn png_size(path: &Path) -> (u32, u32) {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(
            &bytes[..8],
            b"\x89PNG\r\n\x1a\n",
            "{} is no PNG",
            path.display()
        );
        assert_eq!(&bytes[12..16], b"IHDR");
        let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
        (be(16), be(20))
    }

    /// `s1` with a short time limit (debug-build episodes stay short).
    fn short_s1(edit: impl FnOnce(&mut fonav_sim::scenario::ScenarioFile)) -> Scenario {
        let mut file = Scenario::load("s1").unwrap().file;
        file.time_limit_s = Some(8.0);
        edit(&mut file);
        Scenario::from_file("test", file).unwrap()
    }

    fn config(scenario: &Scenario) -> Config {
        ConfigLayers::default().build(Some(scenario)).unwrap()
    }

    fn non_white_rows(sheet: &Image, x: u32, y0: u32, y1: u32) -> usize {
        (y0..y1)
            .filter(|&y| (x..x + CELL_W).any(|xx| sheet.pixel(xx, y) != [255; 3]))
            .count()
    }

    #[test]
    fn gallery_of_two_s1_failures_writes_two_gifs_and_a_sheet() {
        let scenario = Scenario::load("s1").unwrap();
        let config = config(&scenario);
        let spec = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None);
        let failures: Vec<Failure<'_>> = (0..2)
            .map(|run| Failure {
                scenario: &scenario,
                config: &config,
                spec: &spec,
                run,
                seed: run_seed(1, run),
                slug: format!("s1-rpp-{run:04}"),
                caption: format!("s1 {run:04}: at fault, robot 1.42 m/s -> person 1.10 m/s"),
            })
            .collect();
        let dir = scratch("two");
        let (files, sheet) = build(&dir, &failures, 10).unwrap();
        let names: Vec<_> = files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["s1-rpp-0000.gif", "s1-rpp-0001.gif", "gallery.png"]);
        for gif in &files[..2] {
            assert_eq!(&std::fs::read(gif).unwrap()[..6], b"GIF89a");
        }
        assert_eq!(png_size(&files[2]), (2 * CELL_W, TITLE_H + CELL_H));
        let sheet = sheet.unwrap();
        assert_eq!((sheet.width, sheet.height), (2 * CELL_W, TITLE_H + CELL_H));
        // The title and each caption put ink in their bands.
        assert!(non_white_rows(&sheet, 0, 0, TITLE_H) >= 8);
        for k in 0..2 {
            let band = TITLE_H + CELL_H - CAPTION_H;
            assert!(
                non_white_rows(&sheet, k * CELL_W, band, band + CAPTION_H) >= 16,
                "caption {k} drew nothing"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn no_people_several_robots_and_late_people_render_in_a_grid() {
        let lonely = short_s1(|f| f.people.clear());
        let crowd = short_s1(|f| {
            let s2 = Scenario::load("s2").unwrap().file;
            f.robots.extend(s2.robots);
            f.people.extend(s2.people);
            f.people[0].start_delay_s = Some(3.0);
        });
        let (c1, c2) = (config(&lonely), config(&crowd));
        let spec = AgentSpec::new(ControllerKind::Rpp, PredictorKind::Cvm);
        let cases = [(&lonely, &c1), (&crowd, &c2), (&crowd, &c2), (&lonely, &c1)];
        let failures: Vec<Failure<'_>> = cases
            .iter()
            .enumerate()
            .map(|(k, (scenario, config))| Failure {
                scenario,
                config,
                spec: &spec,
                run: k as u32,
                seed: run_seed(7, k as u32),
                slug: "same/slug".into(),
                caption: format!(
                    "case {k}\na caption long enough to wrap onto a third line for sure"
                ),
            })
            .collect();
        let dir = scratch("grid");
        let (files, sheet) = build(&dir, &failures, 20).unwrap();
        assert_eq!(files.len(), 5);
        assert!(files[1].ends_with("same_slug-2.gif"), "{files:?}");
        assert_eq!(
            png_size(files.last().unwrap()),
            (3 * CELL_W, TITLE_H + 2 * CELL_H)
        );
        let sheet = sheet.unwrap();
        // The fourth cell opens the second row; the empty sixth stays white.
        let row2 = TITLE_H + CELL_H;
        assert!(non_white_rows(&sheet, 0, row2, row2 + MAP_H) > 0);
        assert_eq!(non_white_rows(&sheet, 2 * CELL_W, row2, row2 + CELL_H), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn late_people_are_absent_until_they_appear() {
        let scenario = short_s1(|f| f.people[0].start_delay_s = Some(2.0));
        let config = config(&scenario);
        let appear = scenario.person_appear_tick(0, config.timing.tick_s.get());
        assert!(appear > 0);
        let spec = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None);
        let rec = render::record_episode(&scenario, &config, &spec, 0, 3, 1).unwrap();
        assert_eq!(rec.frames.last().unwrap().tick, rec.episode.record.ticks);
        for s in &rec.frames {
            assert_eq!(s.people[0].is_some(), s.tick >= appear, "tick {}", s.tick);
        }
    }

    #[test]
    fn recordings_end_on_the_last_tick_whatever_the_decimation() {
        let scenario = short_s1(|_| {});
        let config = config(&scenario);
        let spec = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None);
        let rec = render::record_episode(&scenario, &config, &spec, 0, 3, 7).unwrap();
        let ticks: Vec<u64> = rec.frames.iter().map(|s| s.tick).collect();
        let end = rec.episode.record.ticks;
        assert_eq!(ticks.last(), Some(&end));
        assert!(ticks[..ticks.len() - 1].iter().all(|t| t % 7 == 0));
    }

    /// A sample gallery of the built-in scenarios with RPP, to look at:
    /// `FONAV_GALLERY_SAMPLE=DIR cargo test --release -p fonav gallery_sample -- --ignored`.
    #[test]
    #[ignore = "writes a sample gallery into $FONAV_GALLERY_SAMPLE"]
    fn gallery_sample() {
        let dir = PathBuf::from(std::env::var("FONAV_GALLERY_SAMPLE").expect("a directory"));
        let names = ["s1", "s2", "s3", "s4"];
        let scenarios: Vec<Scenario> = names.iter().map(|n| Scenario::load(n).unwrap()).collect();
        let configs: Vec<Config> = scenarios.iter().map(config).collect();
        let spec = AgentSpec::new(ControllerKind::Rpp, PredictorKind::Cvm);
        let failures: Vec<Failure<'_>> = scenarios
            .iter()
            .zip(&configs)
            .zip(names)
            .map(|((scenario, config), name)| {
                let seed = run_seed(1, 0);
                let rec = render::record_episode(scenario, config, &spec, 0, seed, 1).unwrap();
                let r = &rec.episode.record;
                Failure {
                    scenario,
                    config,
                    spec: &spec,
                    run: 0,
                    seed,
                    slug: format!("{name}-rpp-0000"),
                    caption: format!(
                        "{name} 0000: {}\nafter {:.1} s",
                        match r.collision {
                            Some(Collision::RobotPerson { robot, person }) => {
                                format!("robot {robot} hit person {person}")
                            }
                            Some(c) => format!("{c:?}"),
                            None => format!("{:?}", r.end),
                        },
                        r.ticks as f64 * config.timing.tick_s.get()
                    ),
                }
            })
            .collect();
        for f in write_gallery(&dir, &failures).unwrap() {
            eprintln!("{}", f.display());
        }
    }
}
