//! The GIFs' side panel: scenario, time and tick, each robot's speed in its colour (and the
//! way past people its MPC chose, when it chose one), and a legend of what the map shows, so
//! a frame explains itself without the command line.

use super::{PERSON, ROBOT_COLOURS, Scene, Snapshot, WALL};
use crate::fonts::{self, SANS};
use fonav_shared_types::Decision;
use fonav_sim::Collision;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The panel's width, px.
pub(super) const WIDTH: u32 = 200;
/// One text line, px.
const LINE: i32 = 17;
const PAD: i32 = 8;

/// What the panel shows beside every frame of one GIF.
pub(super) struct Panel<'a> {
    pub(super) scene: Scene<'a>,
    pub(super) tick_s: f64,
    pub(super) robots: usize,
    /// Whether the frames carry plans / forecast ellipses (a legend entry only then).
    pub(super) plans: bool,
    pub(super) ellipses: bool,
}

/// A legend entry's symbol.
enum Symbol {
    Disc(RGBColor),
    Line(RGBAColor, u32),
    Blob(RGBAColor),
    Square(RGBColor),
    Ring,
}

impl Panel<'_> {
    fn legend(&self) -> Vec<(Symbol, &'static str)> {
        let robot = ROBOT_COLOURS[0];
        let mut items = vec![
            (Symbol::Disc(robot), "robot (line: heading)"),
            (Symbol::Line(robot.mix(0.35), 1), "route"),
        ];
        if self.plans {
            items.push((Symbol::Line(robot.to_rgba(), 2), "plan (MPC horizon)"));
        }
        items.push((Symbol::Disc(PERSON), "person"));
        if self.ellipses {
            items.push((Symbol::Blob(PERSON.mix(0.3)), "predicted (pale: later)"));
        }
        items.push((Symbol::Square(WALL), "shelf / wall"));
        items.push((Symbol::Ring, "contact (last frame)"));
        items
    }

    /// The height it needs, px.
    pub(super) fn height(&self) -> u32 {
        let lines = 2 + 1 + self.robots + 1 + self.legend().len() + 1;
        (2 * PAD + LINE * lines as i32 + 2 * PAD) as u32
    }

    /// Draws the panel for `snap` onto `area`.
    pub(super) fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        snap: &Snapshot,
        contact: Option<Collision>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        fonts::register();
        area.fill(&WHITE)?;
        let (_, h) = area.dim_in_pixel();
        area.draw(&PathElement::new(
            vec![(0, 0), (0, h as i32)],
            RGBColor(180, 180, 180).stroke_width(1),
        ))?;
        let text = (SANS, 13).into_font().color(&BLACK);
        let bold = (SANS, 13).into_font().style(FontStyle::Bold).color(&BLACK);
        let mut y = PAD;
        area.draw(&Text::new(
            self.scene.scenario.file.name.clone(),
            (PAD, y),
            bold.clone(),
        ))?;
        y += LINE;
        let t = snap.tick as f64 * self.tick_s;
        area.draw(&Text::new(
            format!("t = {t:.1} s   tick {}", snap.tick),
            (PAD, y),
            text.clone(),
        ))?;
        y += LINE + PAD;
        area.draw(&Text::new("speed command", (PAD, y), bold.clone()))?;
        y += LINE;
        for i in 0..self.robots {
            let c = ROBOT_COLOURS[i % ROBOT_COLOURS.len()];
            area.draw(&Circle::new((PAD + 6, y + 7), 6, c.filled()))?;
            let v = snap.speeds.get(i).copied().unwrap_or(0.0);
            let decision = match snap.decisions.get(i).copied().flatten() {
                Some(d) => format!("  {}", d.name()),
                None => String::new(),
            };
            area.draw(&Text::new(
                format!("robot {i}: {v:+.2} m/s{decision}"),
                (PAD + 18, y),
                text.clone(),
            ))?;
            y += LINE;
        }
        y += PAD;
        area.draw(&Text::new("legend", (PAD, y), bold.clone()))?;
        y += LINE;
        for (symbol, label) in self.legend() {
            let (cx, cy) = (PAD + 6, y + 7);
            match symbol {
                Symbol::Disc(c) => area.draw(&Circle::new((cx, cy), 6, c.filled()))?,
                Symbol::Line(c, w) => area.draw(&PathElement::new(
                    vec![(PAD, cy), (PAD + 14, cy)],
                    c.stroke_width(w),
                ))?,
                Symbol::Blob(c) => area.draw(&Circle::new((cx, cy), 7, c.filled()))?,
                Symbol::Square(c) => area.draw(&Rectangle::new(
                    [(PAD, cy - 6), (PAD + 12, cy + 6)],
                    c.filled(),
                ))?,
                Symbol::Ring => {
                    area.draw(&Circle::new((cx, cy), 6, BLACK.stroke_width(2)))?;
                }
            }
            area.draw(&Text::new(label, (PAD + 18, y), text.clone()))?;
            y += LINE;
        }
        if let Some(c) = contact {
            let what = match c {
                Collision::RobotPerson { robot, person } => {
                    format!("robot {robot} - person {person}")
                }
                Collision::RobotRobot { a, b } => format!("robot {a} - robot {b}"),
                Collision::RobotStatic { robot } => format!("robot {robot} - static"),
            };
            let red = (SANS, 13)
                .into_font()
                .style(FontStyle::Bold)
                .color(&RGBColor(200, 0, 0));
            area.draw(&Text::new(format!("contact: {what}"), (PAD, y + PAD), red))?;
        }
        Ok(())
    }
}

/// Each robot's decisions counted over `frames`, with the first tick of each ("robot 0: go 12
/// from t1, yield 3 from t40"), so a GIF's
/// interesting stretch can be found without watching it; `None` when no robot decided.
pub(super) fn decision_tally(frames: &[Snapshot]) -> Option<String> {
    let robots = frames.iter().map(|f| f.decisions.len()).max().unwrap_or(0);
    let lines: Vec<String> = (0..robots)
        .filter_map(|i| {
            let counts: Vec<String> = Decision::ALL
                .iter()
                .filter_map(|&d| {
                    let mut ticks = frames
                        .iter()
                        .filter(|f| f.decisions.get(i) == Some(&Some(d)))
                        .map(|f| f.tick);
                    let first = ticks.next()?;
                    Some(format!("{} {} from t{first}", d.name(), 1 + ticks.count()))
                })
                .collect();
            (!counts.is_empty()).then(|| format!("robot {i}: {}", counts.join(", ")))
        })
        .collect();
    (!lines.is_empty()).then(|| lines.join("; "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(tick: u64, decisions: Vec<Option<Decision>>) -> Snapshot {
        Snapshot {
            tick,
            robots: Vec::new(),
            speeds: Vec::new(),
            decisions,
            people: Vec::new(),
            plans: Vec::new(),
            ellipses: Vec::new(),
        }
    }

    #[test]
    fn the_tally_counts_each_robots_decisions_in_their_order() {
        let (go, y) = (Some(Decision::Go), Some(Decision::Yield));
        let frames = [
            frame(3, vec![go, None]),
            frame(6, vec![y, Some(Decision::PassLeft)]),
            frame(9, vec![go, None]),
        ];
        assert_eq!(
            decision_tally(&frames).as_deref(),
            Some("robot 0: go 2 from t3, yield 1 from t6; robot 1: pass-left 1 from t6")
        );
        assert_eq!(decision_tally(&[frame(3, vec![None, None])]), None);
    }
}
