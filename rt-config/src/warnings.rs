//! Keys whose value has no effect under the rest of the configuration: allowed, but warned
//! about, so that a user who switches one on learns why nothing changes.

use crate::{Config, MpcSolver, PredictorNetwork};

/// A key that is set (switched on) but has no effect, and why.
///
/// `Display` renders one line starting with `config warning:`, e.g.
///
/// ```text
/// config warning: key `mpc.cvm_critical` = true has no effect: it acts only with mpc.static_constraints = true
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigWarning {
    /// Full dotted key path, e.g. `mpc.cvm_critical`.
    pub key: &'static str,
    /// Its value, as TOML text.
    pub value: String,
    /// Why the value has no effect.
    pub reason: String,
}

impl std::fmt::Display for ConfigWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "config warning: key `{}` = {} has no effect: {}",
            self.key, self.value, self.reason
        )
    }
}

/// Both push the plan sideways, towards walls that only the static constraints hold the
/// robot off, so the MPC uses them only with those on.
const NEEDS_STATIC: &str = "it acts only with mpc.static_constraints = true";

/// The SCP loop's own settings.
const ONLY_SCP: &str = "it acts only with mpc.solver = \"scp-clarabel\"";

impl Config {
    /// The keys switched on that have no effect under the other keys, in schema order; empty
    /// for every built-in preset.
    pub fn warnings(&self) -> Vec<ConfigWarning> {
        let m = &self.mpc;
        let base = Config::default_config();
        let defaults = &base.mpc;
        let mut out = Vec::new();
        let mut warn = |key, value: String, reason: &str| {
            out.push(ConfigWarning {
                key,
                value,
                reason: reason.to_string(),
            });
        };
        if m.cvm_critical {
            if !m.cvm_critical_in_effect() {
                warn("mpc.cvm_critical", "true".into(), NEEDS_STATIC);
            } else if self.timing.critical_steps == 0 {
                // Its discs hold p_k for k = 1..=N_crit: none without a critical horizon.
                warn(
                    "mpc.cvm_critical",
                    "true".into(),
                    "there is no critical horizon (timing.critical_steps = 0)",
                );
            }
        }
        if m.standing_critical && !m.standing_critical_in_effect() {
            warn("mpc.standing_critical", "true".into(), NEEDS_STATIC);
        }
        let keep_aside = m.keep_aside_m.get();
        if keep_aside > 0.0 && m.keep_aside_in_effect_m() == 0.0 {
            warn("mpc.keep_aside_m", keep_aside.to_string(), NEEDS_STATIC);
        }
        if m.solver == MpcSolver::Panoc {
            if m.max_sqp_iterations != defaults.max_sqp_iterations {
                warn(
                    "mpc.max_sqp_iterations",
                    m.max_sqp_iterations.to_string(),
                    ONLY_SCP,
                );
            }
            if m.solver_tolerance != defaults.solver_tolerance {
                warn(
                    "mpc.solver_tolerance",
                    m.solver_tolerance.to_string(),
                    ONLY_SCP,
                );
            }
        }
        if m.q_sweep > 0.0 && m.q_sweep_in_effect() == 0.0 {
            warn("mpc.q_sweep", m.q_sweep.to_string(), NEEDS_STATIC);
        }
        if m.keep_aside_meeting && m.keep_aside_in_effect_m() == 0.0 {
            warn(
                "mpc.keep_aside_meeting",
                "true".into(),
                "it acts only on the keep-aside lane (mpc.keep_aside_m > 0 with \
                 mpc.static_constraints = true)",
            );
        }
        let stall = m.stall_decisions_s.get();
        if !m.decisions && stall == 0.0 && m.q_encounter != defaults.q_encounter {
            warn(
                "mpc.q_encounter",
                m.q_encounter.to_string(),
                "it judges the decisions' candidates (mpc.decisions = true or \
                 mpc.stall_decisions_s > 0)",
            );
        }
        if stall > 0.0 && m.stall_decisions_in_effect_s() == 0.0 {
            warn("mpc.stall_decisions_s", stall.to_string(), NEEDS_STATIC);
        } else if m.decisions && stall != defaults.stall_decisions_s.get() {
            warn(
                "mpc.stall_decisions_s",
                stall.to_string(),
                "with mpc.decisions = true the decisions are solved whenever people are near",
            );
        }
        if m.turn_around_deg == 0.0 && m.turn_clear_m.get() != defaults.turn_clear_m.get() {
            warn(
                "mpc.turn_clear_m",
                m.turn_clear_m.get().to_string(),
                "it acts only with mpc.turn_around_deg > 0",
            );
        }
        let s = &self.safety;
        if !(s.enabled && s.evade) {
            for (key, value, default) in [
                (
                    "safety.evade_horizon_s",
                    s.evade_horizon_s.get(),
                    base.safety.evade_horizon_s.get(),
                ),
                (
                    "safety.evade_margin_m",
                    s.evade_margin_m.get(),
                    base.safety.evade_margin_m.get(),
                ),
            ] {
                if value != default {
                    warn(
                        key,
                        value.to_string(),
                        "it acts only with safety.enabled = true and safety.evade = true",
                    );
                }
            }
        }
        if self.predictor.quantized && self.predictor.network == PredictorNetwork::Student {
            warn(
                "predictor.network",
                "\"student\"".into(),
                "predictor.quantized = true runs the teacher's int8 model (no int8 student is shipped)",
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PRESETS;

    fn config(sets: &[(&str, &str)]) -> Config {
        sets.iter()
            .fold(Config::builder(), |b, (k, v)| b.set(k, v))
            .build()
            .unwrap()
    }

    #[test]
    fn the_built_in_presets_warn_about_nothing() {
        for name in PRESETS {
            let cfg = Config::builder().preset(name).build().unwrap();
            assert_eq!(cfg.warnings(), [], "preset {name}");
        }
    }

    #[test]
    fn cvm_critical_and_keep_aside_warn_without_static_constraints() {
        // The defaults switch the first three on (keep_aside_m = 0.6) and static constraints on.
        let cfg = config(&[
            ("mpc.static_constraints", "false"),
            ("mpc.keep_aside_meeting", "true"),
        ]);
        let w = cfg.warnings();
        assert_eq!(w.len(), 5, "{w:?}");
        assert_eq!(
            w[0].to_string(),
            "config warning: key `mpc.cvm_critical` = true has no effect: it acts only with \
             mpc.static_constraints = true"
        );
        assert_eq!(
            (w[1].key, w[1].reason.as_str()),
            ("mpc.standing_critical", NEEDS_STATIC)
        );
        assert_eq!((w[2].key, w[2].value.as_str()), ("mpc.keep_aside_m", "0.6"));
        assert_eq!(w[2].reason, NEEDS_STATIC);
        assert_eq!(w[3].key, "mpc.keep_aside_meeting");
        assert_eq!(
            (w[4].key, w[4].reason.as_str()),
            ("mpc.stall_decisions_s", NEEDS_STATIC)
        );
    }

    #[test]
    fn the_scp_settings_warn_under_panoc_only_when_changed() {
        // Under PANOC, QPs and Clarabel's tolerance do not exist; the defaults stay silent.
        assert_eq!(config(&[("mpc.solver", "panoc")]).warnings(), []);
        let w = config(&[
            ("mpc.solver", "panoc"),
            ("mpc.max_sqp_iterations", "5"),
            ("mpc.solver_tolerance", "1e-5"),
        ])
        .warnings();
        let keys: Vec<_> = w.iter().map(|w| (w.key, w.value.as_str())).collect();
        assert_eq!(
            keys,
            [
                ("mpc.max_sqp_iterations", "5"),
                ("mpc.solver_tolerance", "0.00001")
            ]
        );
        assert!(w.iter().all(|w| w.reason == ONLY_SCP));
        let scp = [("mpc.max_sqp_iterations", "5")];
        assert_eq!(config(&scp).warnings(), []);
    }

    #[test]
    fn the_sweep_warns_without_static_constraints_and_not_when_off() {
        let on = [("mpc.static_constraints", "false"), ("mpc.q_sweep", "300")];
        let w: Vec<_> = config(&on)
            .warnings()
            .into_iter()
            .filter(|w| w.key == "mpc.q_sweep")
            .collect();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(
            (w[0].value.as_str(), w[0].reason.as_str()),
            ("300", NEEDS_STATIC)
        );
        let off = [("mpc.static_constraints", "false"), ("mpc.q_sweep", "0")];
        assert!(
            config(&off)
                .warnings()
                .iter()
                .all(|w| w.key != "mpc.q_sweep")
        );
    }

    #[test]
    fn the_int8_teacher_overrides_the_student() {
        let w = config(&[("predictor.quantized", "true")]).warnings();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].key, "predictor.network");
        let teacher = [
            ("predictor.quantized", "true"),
            ("predictor.network", "teacher"),
        ];
        assert_eq!(config(&teacher).warnings(), []);
    }

    #[test]
    fn the_turns_clearance_warns_only_with_the_turn_off() {
        let w = config(&[("mpc.turn_around_deg", "0"), ("mpc.turn_clear_m", "5")]).warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!((w[0].key, w[0].value.as_str()), ("mpc.turn_clear_m", "5"));
        assert_eq!(config(&[("mpc.turn_clear_m", "5")]).warnings(), []);
    }

    #[test]
    fn keys_switched_off_do_not_warn() {
        let cfg = config(&[
            ("mpc.static_constraints", "false"),
            ("mpc.cvm_critical", "false"),
            ("mpc.standing_critical", "false"),
            ("mpc.keep_aside_m", "0"),
            ("mpc.stall_decisions_s", "0"),
        ]);
        assert_eq!(cfg.warnings(), []);
        // Only the one still on warns.
        let cfg = config(&[
            ("mpc.static_constraints", "false"),
            ("mpc.cvm_critical", "false"),
            ("mpc.standing_critical", "false"),
            ("mpc.keep_aside_m", "0.25"),
            ("mpc.stall_decisions_s", "0"),
        ]);
        let w = cfg.warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(
            (w[0].key, w[0].value.as_str()),
            ("mpc.keep_aside_m", "0.25")
        );
    }

    #[test]
    fn cvm_critical_warns_without_a_critical_horizon() {
        let cfg = config(&[("timing.critical_steps", "0")]);
        let w = cfg.warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].key, "mpc.cvm_critical");
        assert_eq!(
            w[0].reason,
            "there is no critical horizon (timing.critical_steps = 0)"
        );
        assert_eq!(config(&[("timing.critical_steps", "1")]).warnings(), []);
    }

    #[test]
    fn the_evasion_keys_warn_without_evasion() {
        let on = [("safety.evade_horizon_s", "2"), ("safety.evade", "true")];
        assert_eq!(config(&on).warnings(), []);
        // Evasion is off by default.
        let w = config(&[("safety.evade_horizon_s", "2")]).warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(
            (w[0].key, w[0].value.as_str()),
            ("safety.evade_horizon_s", "2")
        );
        let w = config(&[
            ("safety.evade_margin_m", "0.2"),
            ("safety.evade", "true"),
            ("safety.enabled", "false"),
        ])
        .warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].key, "safety.evade_margin_m");
    }

    #[test]
    fn the_decision_keys_warn_only_where_they_cannot_act() {
        assert_eq!(config(&[]).warnings(), []);
        // The judge acts with decisions on or when stalled.
        assert_eq!(config(&[("mpc.q_encounter", "10")]).warnings(), []);
        let off = [("mpc.q_encounter", "10"), ("mpc.stall_decisions_s", "0")];
        let w = config(&off).warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!((w[0].key, w[0].value.as_str()), ("mpc.q_encounter", "10"));
        let on = config(&[("mpc.q_encounter", "10"), ("mpc.decisions", "true")]);
        assert_eq!(on.warnings(), []);
        // Always deciding, a changed stall time does nothing.
        let w = config(&[("mpc.decisions", "true"), ("mpc.stall_decisions_s", "5")]).warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].key, "mpc.stall_decisions_s");
    }
}
