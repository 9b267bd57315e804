//! Reading a run directory back: every `<process>.hlog`, intervals merged per (process, stage).

use crate::{LOG_EXTENSION, LatencyError, NS_PER_MS, SIGNIFICANT_DIGITS};
use base64::Engine as _;
use hdrhistogram::Histogram;
use hdrhistogram::serialization::Deserializer;
use hdrhistogram::serialization::interval_log::{IntervalLogIterator, LogEntry, LogIteratorError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One stage of one process over a whole run (all intervals and restarts merged).
///
/// Quantiles are HdrHistogram's: the highest value equivalent to the recorded one at 3
/// significant digits, so a reported value may exceed the exact one by up to 0.1 %.
#[derive(Debug, Clone)]
pub struct StageSummary {
    /// The process (the log's header, else its file name).
    pub process: String,
    /// The stage (the interval-log tag).
    pub stage: String,
    /// Values recorded.
    pub count: u64,
    /// Median, ms.
    pub p50_ms: f64,
    /// 90th percentile, ms.
    pub p90_ms: f64,
    /// 99th percentile, ms.
    pub p99_ms: f64,
    /// 99.9th percentile, ms.
    pub p999_ms: f64,
    /// Largest value, ms.
    pub max_ms: f64,
    /// The budget from the log's header; `None` for a tag the header does not declare.
    pub budget_ms: Option<f64>,
    /// Values above the budget (`count - count_between(0, budget)`, so values within 0.1 %
    /// above it may count as within); `None` without a budget.
    pub over_budget: Option<u64>,
    /// Values the recorder dropped because its channel was full (all restarts added up).
    pub dropped: u64,
    /// The merged histogram, nanoseconds.
    histogram: Histogram<u64>,
}

impl StageSummary {
    /// Whether the p99 is over the budget (false without a budget or without values).
    pub fn p99_over_budget(&self) -> bool {
        self.budget_ms
            .is_some_and(|b| self.count > 0 && self.p99_ms > b)
    }

    /// The value at quantile `q` (0 ..= 1) in ms; 0 without values.
    pub fn quantile_ms(&self, q: f64) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        self.histogram.value_at_quantile(q.clamp(0.0, 1.0)) as f64 / NS_PER_MS
    }

    /// The smallest value in ms; 0 without values.
    pub fn min_ms(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        self.histogram.min() as f64 / NS_PER_MS
    }
}

/// What one log file declares and contains.
#[derive(Default)]
struct FileData {
    process: Option<String>,
    /// Stages in the order first declared, with the latest budget.
    declared: Vec<(String, f64)>,
    /// Drop totals per stage, summed over finished sections.
    dropped: HashMap<String, u64>,
    /// Drop totals of the section being read (each is cumulative within its section).
    section_drops: HashMap<String, u64>,
    /// Tags in the order first seen, merged.
    histograms: Vec<(String, Histogram<u64>)>,
}

/// Reads every `*.hlog` in `dir` and returns one summary per (process, stage): processes in
/// file-name order, stages in declaration order, then any undeclared tags. Declared stages
/// without values are included with `count` 0. An empty directory gives an empty list.
pub fn read_run(dir: impl AsRef<Path>) -> Result<Vec<StageSummary>, LatencyError> {
    let dir = dir.as_ref();
    let io_err = |action, path: &Path| {
        let path = path.to_path_buf();
        move |source| LatencyError::Io {
            action,
            path,
            source,
        }
    };
    let mut logs: Vec<PathBuf> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_err("reading", dir))? {
        let path = entry.map_err(io_err("reading", dir))?.path();
        if path.extension().is_some_and(|e| e == LOG_EXTENSION) && path.is_file() {
            logs.push(path);
        }
    }
    logs.sort();
    let mut out = Vec::new();
    for path in logs {
        let bytes = std::fs::read(&path).map_err(io_err("reading", &path))?;
        let data = parse_file(&path, &bytes)?;
        out.extend(summarise(&path, data));
    }
    Ok(out)
}

/// Parses one log. A last line without its newline is a write torn by a kill: left out.
fn parse_file(path: &Path, bytes: &[u8]) -> Result<FileData, LatencyError> {
    let complete = match bytes.iter().rposition(|&b| b == b'\n') {
        Some(i) => &bytes[..=i],
        None => &[],
    };
    let parse_err = |line: usize, what: String| LatencyError::Parse {
        path: path.to_path_buf(),
        line,
        what,
    };
    let mut data = FileData::default();
    // Pass 1: fonav's header comments, which the interval-log parser skips.
    for (i, line) in complete.split(|&b| b == b'\n').enumerate() {
        let Some(rest) = line.strip_prefix(b"#fonav-") else {
            continue;
        };
        let text = std::str::from_utf8(rest).map_err(|_| parse_err(i + 1, "not UTF-8".into()))?;
        let (kind, fields) = text.split_once(' ').unwrap_or((text, ""));
        let field = |key: &str| {
            fields
                .split(' ')
                .find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='))
                .ok_or_else(|| parse_err(i + 1, format!("#fonav-{kind} without {key}=")))
        };
        match kind {
            "latency" => {
                let unit = field("unit")?;
                if unit != "ns" {
                    return Err(parse_err(i + 1, format!("unit {unit:?}, expected \"ns\"")));
                }
                data.process = Some(field("process")?.to_string());
                // A restart: the previous section's drop totals are final.
                for (stage, n) in data.section_drops.drain() {
                    *data.dropped.entry(stage).or_default() += n;
                }
            }
            "stage" => {
                let name = field("name")?.to_string();
                let raw = field("budget_ms")?;
                let budget = raw
                    .parse::<f64>()
                    .ok()
                    .filter(|b| b.is_finite() && *b > 0.0)
                    .ok_or_else(|| parse_err(i + 1, format!("budget_ms={raw} is not > 0")))?;
                match data.declared.iter_mut().find(|(n, _)| *n == name) {
                    Some(d) => d.1 = budget,
                    None => data.declared.push((name, budget)),
                }
            }
            "dropped" => {
                let name = field("name")?.to_string();
                let raw = field("total")?;
                let total = raw
                    .parse::<u64>()
                    .map_err(|_| parse_err(i + 1, format!("total={raw} is not a count")))?;
                data.section_drops.insert(name, total);
            }
            // Written by a newer recorder: nothing this reader needs.
            _ => {}
        }
    }
    for (stage, n) in data.section_drops.drain() {
        *data.dropped.entry(stage).or_default() += n;
    }

    // Pass 2: the intervals, merged per tag.
    let line_of = |offset: usize| {
        complete[..offset.min(complete.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    };
    let mut deserializer = Deserializer::new();
    let mut decoded = Vec::new();
    for entry in IntervalLogIterator::new(complete) {
        let interval = match entry {
            Ok(LogEntry::Interval(h)) => h,
            Ok(LogEntry::StartTime(_) | LogEntry::BaseTime(_)) => continue,
            Err(LogIteratorError::ParseError { offset }) => {
                return Err(parse_err(
                    line_of(offset),
                    "not an interval-log line".into(),
                ));
            }
        };
        let encoded = interval.encoded_histogram();
        // The encoded text is a slice of `complete`: its position gives the line number.
        let offset = (encoded.as_ptr() as usize).saturating_sub(complete.as_ptr() as usize);
        let tag = interval.tag().map_or("", |t| t.as_str()).to_string();
        decoded.clear();
        base64::engine::general_purpose::STANDARD
            .decode_vec(encoded, &mut decoded)
            .map_err(|e| parse_err(line_of(offset), format!("tag {tag:?}: bad base64: {e}")))?;
        let h: Histogram<u64> = deserializer
            .deserialize(&mut decoded.as_slice())
            .map_err(|e| {
                parse_err(
                    line_of(offset),
                    format!("tag {tag:?}: bad histogram: {e:?}"),
                )
            })?;
        let merged = match data.histograms.iter_mut().find(|(t, _)| *t == tag) {
            Some((_, m)) => m,
            None => {
                let m = Histogram::new(SIGNIFICANT_DIGITS).expect("3 digits are valid");
                data.histograms.push((tag.clone(), m));
                &mut data.histograms.last_mut().expect("just pushed").1
            }
        };
        merged
            .add(&h)
            .map_err(|e| parse_err(line_of(offset), format!("tag {tag:?}: cannot merge: {e:?}")))?;
    }
    Ok(data)
}

/// One summary per declared stage (in declaration order), then per undeclared tag.
fn summarise(path: &Path, mut data: FileData) -> Vec<StageSummary> {
    let process = data.process.take().unwrap_or_else(|| {
        path.file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
    });
    let mut names: Vec<(String, Option<f64>)> = data
        .declared
        .iter()
        .map(|(n, b)| (n.clone(), Some(*b)))
        .collect();
    for (tag, _) in &data.histograms {
        if !names.iter().any(|(n, _)| n == tag) {
            names.push((tag.clone(), None));
        }
    }
    names
        .into_iter()
        .map(|(stage, budget_ms)| {
            let histogram = data
                .histograms
                .iter()
                .position(|(t, _)| *t == stage)
                .map(|i| data.histograms.swap_remove(i).1)
                .unwrap_or_else(|| Histogram::new(SIGNIFICANT_DIGITS).expect("3 digits are valid"));
            let count = histogram.len();
            let ms = |q: f64| {
                if count == 0 {
                    0.0
                } else {
                    histogram.value_at_quantile(q) as f64 / NS_PER_MS
                }
            };
            let over_budget = budget_ms.map(|b| {
                let budget_ns = (b * NS_PER_MS).round() as u64;
                // `count_between` clamps a budget past the range to the last bucket (10 s).
                count - histogram.count_between(0, budget_ns).min(count)
            });
            StageSummary {
                dropped: data.dropped.get(&stage).copied().unwrap_or(0),
                process: process.clone(),
                count,
                p50_ms: ms(0.5),
                p90_ms: ms(0.9),
                p99_ms: ms(0.99),
                p999_ms: ms(0.999),
                max_ms: if count == 0 {
                    0.0
                } else {
                    histogram.max() as f64 / NS_PER_MS
                },
                budget_ms,
                over_budget,
                stage,
                histogram,
            }
        })
        .collect()
}
