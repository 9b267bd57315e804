//! Recorder → `.hlog` → `read_run`, with values whose percentiles can be checked by hand.
//!
//! HdrHistogram at 3 significant digits reports the highest value of a value's bucket, so a
//! reported quantile is the exact one or up to 0.1 % above it (`assert_hdr`).

use fonav_latency::{LatencyError, LatencyRecorder, StageSummary, read_run};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-latency-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `reported` is `exact` or at most 0.1 % above it.
fn assert_hdr(reported: f64, exact: f64, what: &str) {
    assert!(
        reported >= exact && reported <= exact * 1.001,
        "{what}: {reported} ms, expected {exact} ms (+0.1 %)"
    );
}

fn find<'a>(all: &'a [StageSummary], process: &str, stage: &str) -> &'a StageSummary {
    all.iter()
        .find(|s| s.process == process && s.stage == stage)
        .unwrap_or_else(|| panic!("{process}/{stage} in {all:?}"))
}

#[test]
fn one_to_a_thousand_microseconds_read_back_with_hand_checked_percentiles() {
    let dir = tmp("known");
    let rec = LatencyRecorder::builder()
        .stage("inference_per_person", 0.9)
        .stage("idle", 3.0)
        .spawn(&dir, "predictor")
        .unwrap();
    let stage = rec.stage_id("inference_per_person").unwrap();
    assert_eq!(rec.stage_id("nope"), None);
    for us in 1..=1000u64 {
        rec.record(stage, us * 1000);
    }
    let done = rec.finish().unwrap();
    assert_eq!(done.dropped, 0);
    assert_eq!(done.path, dir.join("predictor.hlog"));

    let all = read_run(&dir).unwrap();
    assert_eq!(all.len(), 2, "{all:?}");
    let s = find(&all, "predictor", "inference_per_person");
    assert_eq!(s.count, 1000);
    // Rank ⌈q·1000⌉ of 1, 2, …, 1000 µs: 500th, 900th, 990th, 999th, and the max.
    assert_hdr(s.p50_ms, 0.500, "p50");
    assert_hdr(s.p90_ms, 0.900, "p90");
    assert_hdr(s.p99_ms, 0.990, "p99");
    assert_hdr(s.p999_ms, 0.999, "p99.9");
    assert_hdr(s.max_ms, 1.000, "max");
    assert_hdr(s.min_ms(), 0.001, "min");
    assert_eq!(s.budget_ms, Some(0.9));
    // 901..=1000 µs; values are 1 µs apart and buckets here 0.5 µs wide, so the budget's
    // bucket holds only 900 µs itself.
    assert_eq!(s.over_budget, Some(100));
    assert!(s.p99_over_budget());
    assert_eq!(s.dropped, 0);

    // Declared but never recorded: present, empty, within budget.
    let idle = find(&all, "predictor", "idle");
    assert_eq!(
        (idle.count, idle.p99_ms, idle.over_budget),
        (0, 0.0, Some(0))
    );
    assert!(!idle.p99_over_budget());

    let log = std::fs::read_to_string(dir.join("predictor.hlog")).unwrap();
    assert!(
        log.contains("#fonav-latency v1 process=predictor unit=ns"),
        "{log}"
    );
    assert!(
        log.contains("#fonav-stage name=inference_per_person budget_ms=0.9"),
        "{log}"
    );
    assert!(log.contains("#[MaxValueDivisor: 1000000.000]"), "{log}");
    assert_eq!(log.matches("Tag=inference_per_person,").count(), 1, "{log}");
    assert!(
        !log.contains("Tag=idle,"),
        "empty intervals are not written: {log}"
    );
}

#[test]
fn a_full_channel_counts_drops_instead_of_blocking() {
    let dir = tmp("drops");
    // Paused: the writer drains nothing, so exactly `capacity` values fit.
    let mut rec = LatencyRecorder::builder()
        .stage("hop", 0.05)
        .capacity(4)
        .paused()
        .spawn(&dir, "mpc")
        .unwrap();
    let hop = rec.stage_id("hop").unwrap();
    for _ in 0..10 {
        rec.record(hop, 20_000); // 20 µs
    }
    assert_eq!((rec.dropped(), rec.dropped_of(hop)), (6, 6));
    rec.resume();
    let done = rec.finish().unwrap();
    assert_eq!(done.dropped, 6);

    let all = read_run(&dir).unwrap();
    let s = find(&all, "mpc", "hop");
    assert_eq!((s.count, s.dropped, s.over_budget), (4, 6, Some(0)));
    assert_hdr(s.max_ms, 0.020, "max");
    let log = std::fs::read_to_string(dir.join("mpc.hlog")).unwrap();
    assert!(log.contains("#fonav-dropped name=hop total=6"), "{log}");
}

#[test]
fn flushed_intervals_are_readable_before_finish_and_restarts_append() {
    let dir = tmp("intervals");
    let mut rec = LatencyRecorder::builder()
        .stage("solve", 20.0)
        .spawn(&dir, "mpc")
        .unwrap();
    let solve = rec.stage_id("solve").unwrap();
    for ms in 1..=10u64 {
        rec.record(solve, ms * 1_000_000);
    }
    rec.flush().unwrap();
    // What a SIGKILL now would leave: the flushed interval.
    let before = read_run(&dir).unwrap();
    assert_eq!(find(&before, "mpc", "solve").count, 10);

    rec.record(solve, 30_000_000);
    rec.record_duration(solve, std::time::Duration::from_secs(60)); // clamped to 10 s
    rec.finish().unwrap();

    // A restarted mpc appends a second section to the same file.
    let rec = LatencyRecorder::builder()
        .stage("solve", 20.0)
        .capacity(1)
        .paused()
        .spawn(&dir, "mpc")
        .unwrap();
    let solve = rec.stage_id("solve").unwrap();
    rec.record(solve, 5_000_000);
    rec.record(solve, 5_000_000); // dropped: capacity 1, paused
    rec.finish().unwrap();

    let all = read_run(&dir).unwrap();
    assert_eq!(all.len(), 1, "{all:?}");
    let s = find(&all, "mpc", "solve");
    // 1..=10 ms, 30 ms, 10 s, 5 ms: two over 20 ms, one dropped.
    assert_eq!((s.count, s.over_budget, s.dropped), (13, Some(2), 1));
    assert_hdr(s.max_ms, 10_000.0, "max");
    assert_hdr(s.p50_ms, 6.0, "p50"); // 7th of 1,2,3,4,5,5,6,…
    let log = std::fs::read_to_string(dir.join("mpc.hlog")).unwrap();
    assert_eq!(log.matches("#fonav-latency v1").count(), 2, "{log}");
}

#[test]
fn a_torn_last_line_is_ignored_and_cut_off_by_the_next_instance() {
    let dir = tmp("torn");
    let rec = LatencyRecorder::builder()
        .stage("solve", 20.0)
        .spawn(&dir, "mpc")
        .unwrap();
    rec.record(rec.stage_id("solve").unwrap(), 1_000_000);
    rec.finish().unwrap();
    let path = dir.join("mpc.hlog");
    // What a kill in the middle of a write leaves.
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("Tag=solve,3.000,1.000,0.001,HISTFAAAAC");
    std::fs::write(&path, &text).unwrap();
    assert_eq!(find(&read_run(&dir).unwrap(), "mpc", "solve").count, 1);

    let rec = LatencyRecorder::builder()
        .stage("solve", 20.0)
        .spawn(&dir, "mpc")
        .unwrap();
    rec.record(rec.stage_id("solve").unwrap(), 2_000_000);
    rec.finish().unwrap();
    assert_eq!(find(&read_run(&dir).unwrap(), "mpc", "solve").count, 2);
    assert!(
        !std::fs::read_to_string(&path)
            .unwrap()
            .contains("HISTFAAAAC\n")
    );
}

#[test]
fn a_corrupt_line_is_an_error_naming_file_and_line() {
    let dir = tmp("corrupt");
    let rec = LatencyRecorder::builder()
        .stage("solve", 20.0)
        .spawn(&dir, "mpc")
        .unwrap();
    rec.record(rec.stage_id("solve").unwrap(), 1_000_000);
    rec.finish().unwrap();
    let path = dir.join("mpc.hlog");
    let mut text = std::fs::read_to_string(&path).unwrap();
    let lines = text.lines().count();
    text.push_str("this is not a log line\n");
    std::fs::write(&path, &text).unwrap();
    let e = read_run(&dir).unwrap_err();
    assert!(
        matches!(e, LatencyError::Parse { line, .. } if line == lines + 1),
        "{e}"
    );
    assert!(e.to_string().contains("mpc.hlog"), "{e}");
}

#[test]
fn bad_declarations_are_refused_at_spawn() {
    let dir = tmp("bad");
    let e = |b: fonav_latency::LatencyRecorderBuilder, p: &str| b.spawn(&dir, p).unwrap_err();
    assert!(matches!(
        e(LatencyRecorder::builder(), "mpc"),
        LatencyError::NoStages
    ));
    assert!(matches!(
        e(LatencyRecorder::builder().stage("a", 0.0), "mpc"),
        LatencyError::InvalidBudget { .. }
    ));
    assert!(matches!(
        e(LatencyRecorder::builder().stage("a", f64::NAN), "mpc"),
        LatencyError::InvalidBudget { .. }
    ));
    assert!(matches!(
        e(
            LatencyRecorder::builder().stage("a", 1.0).stage("a", 2.0),
            "mpc"
        ),
        LatencyError::DuplicateStage(_)
    ));
    assert!(matches!(
        e(LatencyRecorder::builder().stage("a b", 1.0), "mpc"),
        LatencyError::InvalidName { what: "stage", .. }
    ));
    assert!(matches!(
        e(LatencyRecorder::builder().stage("a", 1.0), "../mpc"),
        LatencyError::InvalidName {
            what: "process",
            ..
        }
    ));
    assert!(!dir.join("mpc.hlog").exists());
}

#[test]
fn an_empty_directory_reads_as_no_stages_and_a_missing_one_as_an_io_error() {
    let dir = tmp("empty");
    std::fs::create_dir_all(&dir).unwrap();
    assert!(read_run(&dir).unwrap().is_empty());
    let e = read_run(dir.join("missing")).unwrap_err();
    assert!(matches!(e, LatencyError::Io { .. }), "{e}");
    assert!(e.to_string().contains("missing"), "{e}");
}

#[test]
fn a_recorder_can_be_shared_by_the_threads_of_a_process() {
    fn shareable<T: Send + Sync>() {}
    shareable::<LatencyRecorder>();
    let dir = tmp("threads");
    let rec = LatencyRecorder::builder()
        .stage("hop", 0.05)
        .spawn(&dir, "grouper")
        .unwrap();
    let hop = rec.stage_id("hop").unwrap();
    std::thread::scope(|s| {
        for t in 0..4u64 {
            let rec = &rec;
            s.spawn(move || {
                for k in 1..=250u64 {
                    rec.record(hop, (t * 250 + k) * 10);
                }
            });
        }
    });
    assert_eq!(rec.finish().unwrap().dropped, 0);
    let all = read_run(&dir).unwrap();
    let s = find(&all, "grouper", "hop");
    // 10, 20, …, 10 000 ns from four threads: exact below 2048 ns, 0.1 % above.
    assert_eq!(s.count, 1000);
    assert_hdr(s.max_ms, 0.010, "max");
    assert_hdr(s.p50_ms, 0.005, "p50");
}

#[test]
fn record_opt_records_at_a_declared_stage_and_nothing_for_none() {
    let dir = tmp("opt");
    let rec = LatencyRecorder::builder()
        .stage("hop", 1.0)
        .spawn(&dir, "world")
        .unwrap();
    let hop = rec.stage_id("hop");
    rec.record_opt(hop, 2_000_000);
    rec.record_opt(rec.stage_id("nope"), 5_000_000);
    rec.record_since_opt(None, std::time::Instant::now());
    rec.finish().unwrap();
    let all = read_run(&dir).unwrap();
    let s = find(&all, "world", "hop");
    assert_eq!(s.count, 1);
    assert_hdr(s.max_ms, 2.0, "max");
}
