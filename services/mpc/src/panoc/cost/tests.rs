use super::*;
use crate::instance::Instance;
use crate::neighbours::{Neighbours, Walker};
use crate::reference::LocalReference;
use fonav_shared_types::{ObstacleForecast, Plan, Pose};

/// The defaults, with reversing priced and the sweep on so that every merit term is checked.
fn params() -> MpcParams {
    let cfg = fonav_rt_config::Config::builder()
        .set("mpc.q_reverse", "5")
        .set("mpc.q_sweep", "100")
        .build()
        .expect("default config");
    MpcParams::from_config(&cfg)
}

fn ellipse(x: f64, y: f64, a: f64, b: f64, angle: f64, weight: f64) -> Ellipse {
    Ellipse {
        centre: DVec2::new(x, y),
        semi_axes: DVec2::new(a, b),
        angle,
        weight,
    }
}

/// Like a recorded tick, but with every kind of term active along the warm start: a person now
/// inside the hard zone, predicted ellipses on the path, a polygon crossed, another robot close,
/// a walker coming head-on (constant-velocity discs, sweep) and a parked robot beside the path.
fn synthetic(p: &MpcParams) -> Instance {
    let n = p.n;
    let points = (0..=n)
        .map(|k| DVec2::new(0.22 * k as f64, 0.05 * (k as f64 * 0.3).sin()))
        .collect();
    let mut slots = vec![vec![
        ellipse(0.6, 0.1, 0.3, 0.2, 0.4, 0.7),
        ellipse(-1.0, 2.0, 0.3, 0.3, 0.0, 0.3),
    ]];
    slots.extend((1..=n).map(|k| {
        vec![
            ellipse(1.0 + 0.1 * k as f64, 0.25, 0.4, 0.25, 0.3, 0.6),
            ellipse(3.0, -0.2 + 0.02 * k as f64, 0.35, 0.5, -0.8, 0.4),
        ]
    }));
    let fleet = Plan {
        robot_id: 7,
        states: (0..=n)
            .map(|k| Pose::new(0.4 + 0.12 * k as f64, -0.45, 0.0))
            .collect(),
        margin_m: 0.0,
    };
    let warm = (0..n)
        .map(|k| {
            let v = 1.0 + if k % 2 == 0 { 0.3 } else { -0.25 };
            Command::new(v, 0.3 * (k as f64 * 0.7).cos())
        })
        .collect();
    Instance {
        robot_id: 0,
        tick: 3,
        s0: Pose::new(0.0, 0.0, 0.05),
        last: Command::new(0.8, 0.1),
        local: LocalReference {
            points,
            final_heading: 0.2,
            v_ref: 1.2,
        },
        forecast: ObstacleForecast { slots },
        statics: vec![vec![[2.0, -0.3], [2.5, -0.3], [2.5, 0.5], [2.0, 0.5]]],
        fleet: vec![fleet],
        warm,
        had_previous: true,
        neighbours: Neighbours {
            walkers: vec![Walker {
                position: DVec2::new(2.2, 0.1),
                velocity: DVec2::new(-1.0, 0.05),
            }],
            parked: vec![DVec2::new(1.2, -0.6)],
            ..Default::default()
        },
    }
}

/// Runs `f` on the PANOC cost of `inst` (it borrows the instance's problem).
fn with_cost<R>(p: &MpcParams, inst: &Instance, f: impl FnOnce(&TickCost<'_>) -> R) -> R {
    inst.with_problem(|tp| f(&TickCost::new(p, tp)))
}

fn with_terminal(mut p: MpcParams) -> MpcParams {
    // The presets zero the terminal weights; the gradient must be right for them too.
    p.cfg.q_terminal_pos = 0.3;
    p.cfg.q_terminal_heading = 0.7;
    p
}

#[test]
fn smooth_cost_plus_prices_is_merit() {
    let p = with_terminal(params());
    let inst = synthetic(&p);
    with_cost(&p, &inst, |tc| {
        let mut f2 = vec![0.0; tc.n2()];
        for scale in [1.0, 0.3, 0.0, 1.4, -0.4] {
            let cmds: Vec<Command> = inst
                .warm
                .iter()
                .map(|c| Command::new(c.v * scale, c.omega * (1.0 - scale)))
                .collect();
            let u = from_commands(&cmds);
            tc.f2(&u, &mut f2);
            let want = inst.merit(&p, &cmds);
            let got = tc.cost(&u) + tc.hard_prices(&f2);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                "scale {scale}: {got} vs merit {want}"
            );
        }
        tc.f2(&from_commands(&inst.warm), &mut f2);
        assert!(
            f2.iter().filter(|v| **v > 0.0).count() >= 3,
            "hard terms inactive: {f2:?}"
        );
    });
}

#[test]
fn ellipse_gap_matches_obstacles_module() {
    let e = ellipse(0.5, -0.2, 0.6, 0.3, 0.9, 1.0);
    for i in 0..200 {
        let t = i as f64 * 0.37;
        let q = DVec2::new(
            0.5 + 1.5 * t.cos() * (0.1 + (t * 0.3).sin().abs()),
            -0.2 + t.sin(),
        );
        let want = ellipse_half_plane(&e, 0.5, q, DVec2::X).gap;
        let (got, _) = ellipse_gap(&e, 0.5, q);
        assert!((got - want).abs() < 1e-12, "{q}: {got} vs {want}");
    }
}

fn check_gradient(tc: &TickCost, u: &[f64], xi: &[f64]) {
    let mut g = vec![0.0; u.len()];
    let val = tc.psi(u, xi, Some(&mut g));
    assert!(
        (val - tc.psi(u, xi, None)).abs() < 1e-12 * val.abs().max(1.0),
        "value changes with the gradient"
    );
    let h = 1e-6;
    for i in 0..u.len() {
        let (mut up, mut um) = (u.to_vec(), u.to_vec());
        up[i] += h;
        um[i] -= h;
        let fd = (tc.psi(&up, xi, None) - tc.psi(&um, xi, None)) / (2.0 * h);
        let tol = 1e-5 * fd.abs().max(g[i].abs()).max(1.0);
        assert!(
            (g[i] - fd).abs() <= tol,
            "∂ψ/∂u[{i}] (c = {}): adjoint {} vs central difference {fd}",
            xi.first().copied().unwrap_or(0.0),
            g[i]
        );
    }
}

#[test]
fn adjoint_gradient_matches_central_differences() {
    let p = with_terminal(params());
    let inst = synthetic(&p);
    with_cost(&p, &inst, |tc| {
        let u = from_commands(&inst.warm);
        // The smooth cost alone, then OpEn's ψ with multipliers that push F1 out of C both ways.
        check_gradient(tc, &u, &[]);
        let y: Vec<f64> = (0..tc.n1())
            .map(|i| 3.0 * ((i as f64) * 1.3).sin())
            .collect();
        for c in [10.0, 250.0] {
            let mut xi = vec![c];
            xi.extend_from_slice(&y);
            check_gradient(tc, &u, &xi);
        }
        // And away from the warm start, where other terms switch on.
        let shifted: Vec<f64> = u
            .iter()
            .enumerate()
            .map(|(i, x)| x * 0.7 + 0.05 * i as f64 % 0.3)
            .collect();
        check_gradient(tc, &shifted, &[10.0; 1]);
        // Creeping, the plan ends on the walker's path (the sweep); reversing, q_reverse acts.
        for scale in [0.1, -0.5] {
            let slow: Vec<f64> = u
                .chunks_exact(2)
                .flat_map(|c| [scale * c[0], c[1]])
                .collect();
            check_gradient(tc, &slow, &[10.0; 1]);
        }
    });
}
