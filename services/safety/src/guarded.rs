//! Any controller behind the filter: its command replaced when not passively safe.

use crate::filter::SafetyFilter;
use fonav_shared_types::{ControlOutput, Controller, Observation, RobotTask, StaticMap};
use std::time::{Duration, Instant};

/// A controller whose every command passes through a [`SafetyFilter`] (or, with none, a
/// controller as it is: what `safety.enabled = false` asks for).
pub struct Guarded<C> {
    inner: C,
    filter: Option<SafetyFilter>,
    robot_id: Option<u32>,
    last_filter: Duration,
}

impl<C> Guarded<C> {
    /// `inner` behind `filter`.
    pub fn new(inner: C, filter: Option<SafetyFilter>) -> Self {
        Self {
            inner,
            filter,
            robot_id: None,
            last_filter: Duration::ZERO,
        }
    }

    /// How long the filter took on the last command (zero without a filter).
    pub fn last_filter_time(&self) -> Duration {
        self.last_filter
    }

    /// The controller behind the filter.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// The controller behind the filter, mutable (a restarted service resumes it).
    pub fn inner_mut(&mut self) -> &mut C {
        &mut self.inner
    }
}

impl<C: Controller> Controller for Guarded<C> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn reset(&mut self, task: &RobotTask, map: &StaticMap) {
        self.inner.reset(task, map);
        if let Some(f) = &mut self.filter {
            f.reset(map);
        }
        self.robot_id = Some(task.robot_id);
    }

    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput {
        let mut out = self.inner.control(obs);
        if let Some(f) = &mut self.filter {
            let t0 = Instant::now();
            (out.command, out.safety) =
                f.filter(obs, self.robot_id, out.command, out.plan.is_some());
            self.last_filter = t0.elapsed();
        }
        out
    }
}
