//! `fonav run --bridge ros2`: predictor, grouper and the MPC under the supervisor, with the ROS 2
//! bridge in the world's place — fonav driving a real (or a ROS 2-simulated) robot.

use crate::error::CliError;
use crate::records::read_json;
use crate::report;
use crate::run::{RunArgs, prepare, status_bar, status_line, stop_flag};
use fonav_ros2::{BridgeCounts, COUNTS_FILE};
use fonav_supervisor::{Event, Supervisor};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// Runs the pipeline behind the bridge until `--duration`, Ctrl-C or the bridge's exit.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    if args.record.is_some() {
        return Err(CliError::Usage(
            "--record: a bridged run has no simulated episodes to record (record the ROS 2 \
             topics with `ros2 bag record -s mcap` instead)"
                .into(),
        ));
    }
    let p = prepare(args, "ros2")?;
    if p.tasks.len() != 1 {
        return Err(CliError::Usage(format!(
            "--bridge ros2 drives one robot; scenario {} has {}",
            p.scenario.file.name,
            p.tasks.len()
        )));
    }
    let r = &p.config.ros2;
    let cmd_type = if r.cmd_vel_stamped {
        "geometry_msgs/msg/TwistStamped"
    } else {
        "geometry_msgs/msg/Twist"
    };
    eprintln!(
        "ros2 bridge, DDS domain {}, frame {:?}\n  in:  {} people_msgs/msg/People, {} \
         nav_msgs/msg/Odometry, {} nav_msgs/msg/Path\n  out: {} {cmd_type}, {} \
         nav_msgs/msg/Path, {} visualization_msgs/msg/MarkerArray\n  run directory {}",
        r.domain_id,
        r.frame_id,
        r.people_topic,
        r.odom_topic,
        r.route_topic,
        r.cmd_vel_topic,
        r.plan_topic,
        r.markers_topic,
        p.dir.display()
    );
    let stop = stop_flag();
    let t0 = Instant::now();
    let mut sup = Supervisor::start(p.spec.clone()).map_err(|e| CliError::Run(e.to_string()))?;
    let bar = status_bar(args.json);
    let mut main_code = None;
    while !stop.load(Ordering::Relaxed) && main_code.is_none() {
        for e in sup.poll().map_err(|e| CliError::Run(e.to_string()))? {
            if let Event::MainExited { code } = e {
                main_code = Some(code);
            }
        }
        bar.set_message(status_line(&sup));
        bar.tick();
        std::thread::sleep(Duration::from_millis(50));
    }
    bar.finish_and_clear();
    sup.stop_all();
    let restarts: u32 = sup.procs.iter().map(|p| p.restarts).sum();
    drop(sup);
    let leftovers = fonav_supervisor::remove_shm_leftovers(&p.spec.prefix);
    if let Some(code) = main_code.filter(|c| *c != Some(0)) {
        return Err(CliError::Run(format!(
            "the bridge exited with {code:?}; see {}/ros2.log",
            p.dir.display()
        )));
    }
    let counts: BridgeCounts = read_json(&p.dir.join(COUNTS_FILE))?;
    if args.json {
        let mut v = serde_json::to_value(counts).map_err(|e| CliError::Run(e.to_string()))?;
        v["restarts"] = restarts.into();
        v["shm_leftovers"] = leftovers.into();
        v["run_dir"] = p.dir.display().to_string().into();
        say!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        return Ok(());
    }
    say!(
        "ros2 bridge: {} ticks in {:.1} s; commands from the MPC {}, held {}, zero on the \
         timeout {}; stale odometry {}, stale people {}, wrong frame {}, non-finite {}, routes \
         {}; restarts {restarts}",
        counts.ticks,
        t0.elapsed().as_secs_f64(),
        counts.fresh_commands,
        counts.held,
        counts.braked,
        counts.stale_odom,
        counts.stale_people,
        counts.wrong_frame,
        counts.non_finite,
        counts.routes,
    );
    report::run(&report::ReportArgs {
        run_dir: p.dir.clone(),
        json: false,
    })
}
