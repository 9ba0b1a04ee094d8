//! Walking acceptance (issue 5): the default humanoid walks on even.json and up and down ladder.json with
//! δh = 0.04 m and, by `--set terrain.rise=0.02`, 0.02 m, for the paper's three visual-lifting gain sets, and the
//! simulator's invariants hold along every walk. The nine runs are made once (two threads) and shared by the
//! tests below.

use posture_opt::problem::Problem;
use posture_opt::simulate::walk::{self, EventKind, WalkResult};
use posture_opt::simulate::PAPER_GAINS;
use std::path::Path;
use std::sync::OnceLock;

struct Case {
    name: &'static str,
    problem: Problem,
    plan: posture_opt::gait::plan::GaitPlan,
    runs: Vec<WalkResult>,
}

fn load(file: &str, set: &[&str]) -> Problem {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Problem::load_with(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(file), &set).unwrap()
}

fn cases() -> &'static [Case] {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let specs: [(&str, &str, &[&str]); 3] = [
            ("even", "even.json", &[]),
            ("ladder 0.04", "ladder.json", &[]),
            ("ladder 0.02", "ladder.json", &["terrain.rise=0.02"]),
        ];
        std::thread::scope(|s| {
            let handles: Vec<_> = specs
                .iter()
                .map(|&(name, file, set)| {
                    s.spawn(move || {
                        let problem = load(file, set);
                        let plan = walk::prepare(&problem.walk_inputs(), &problem.spec.posture).unwrap();
                        let runs = PAPER_GAINS
                            .iter()
                            .map(|&g| walk::run(&problem.walk_inputs(), &plan, g, &mut |_, _| {}).unwrap())
                            .collect();
                        Case {
                            name,
                            problem,
                            plan,
                            runs,
                        }
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        })
    })
}

/// ≥ 6 steps without falling, for every terrain and gain set; on the ladders the walk goes up to the top tread
/// and back down to the ground beyond the last riser.
#[test]
fn walks_six_steps_or_more_without_falling() {
    for c in cases() {
        let top = c.problem.spec.terrain.steps_up as f64 * c.problem.spec.terrain.rise;
        let end = c.problem.spec.terrain.start
            + (c.problem.spec.terrain.steps_up + c.problem.spec.terrain.steps_down) as f64
                * c.problem.spec.terrain.tread;
        for r in &c.runs {
            let s = &r.summary;
            eprintln!(
                "{} {}: {}/{} steps, fell {}, head error rms {:.4} m max {:.4} m, ZMP margin {:.4} m, DRMSI mean {:.1}, \
                 penetration {:.3e} m, slip {:.4} m, rtf {:.0}",
                c.name,
                s.label,
                s.steps_completed,
                s.steps_planned,
                s.fell,
                s.head_error_rms,
                s.head_error_max,
                s.zmp_margin_min,
                s.drmsi.all.mean,
                s.invariants.max_penetration,
                s.slip_distance,
                s.real_time_factor
            );
            assert!(
                !s.fell,
                "{} {} fell at {:?} ({:?})",
                c.name, s.label, s.fall_time, s.fall_reason
            );
            assert!(
                s.steps_completed >= 6,
                "{} {}: {} steps",
                c.name,
                s.label,
                s.steps_completed
            );
            assert!(r.events.iter().all(|e| e.kind != EventKind::Fall));
            if c.name.starts_with("ladder") {
                let landed: Vec<(f64, f64)> = s
                    .steps
                    .iter()
                    .filter(|st| st.completed)
                    .map(|st| {
                        (
                            st.landed_x,
                            c.problem.spec.terrain.height(st.landed_x + c.plan.foot.centre()),
                        )
                    })
                    .collect();
                assert!(
                    landed.iter().any(|&(_, z)| (z - top).abs() < 1e-9),
                    "{}: never on the top tread",
                    c.name
                );
                assert!(
                    landed.iter().any(|&(x, z)| z == 0.0 && x > end),
                    "{}: never back on the ground beyond the ladder",
                    c.name
                );
            }
        }
    }
}

/// Penetration stays below 2 mm with the default contact settings, and the tangential contact force never
/// exceeds μ·N, at every integration step of every walk.
#[test]
fn penetration_and_friction_cone_hold_along_every_walk() {
    for c in cases() {
        for r in &c.runs {
            let inv = &r.summary.invariants;
            assert!(
                inv.max_penetration < 2e-3,
                "{} {}: {:.3e} m",
                c.name,
                r.summary.label,
                inv.max_penetration
            );
            assert!(inv.max_penetration > 1e-5, "no load on the contacts?");
            assert!(
                inv.max_friction_cone_excess <= 1e-9,
                "{}: {:e} N",
                c.name,
                inv.max_friction_cone_excess
            );
        }
    }
}

/// The ZMP from the model's momentum rate (RNEA on the simulated accelerations, in the runner) equals the centre
/// of pressure of the contact forces recomputed here from the recorded contact points' positions and forces, at
/// every output sample with ground contact, to 1e-6 m. Both are the point where the ground-reaction wrench has
/// no moment; they agree only if the integrator applied exactly the recorded contact forces.
#[test]
fn zmp_from_momentum_rate_equals_centre_of_pressure_at_every_sample() {
    for c in cases() {
        for r in &c.runs {
            let names: Vec<String> = ["r_heel", "r_ball", "r_toe_tip", "l_heel", "l_ball", "l_toe_tip"]
                .iter()
                .map(|s| s.to_string())
                .collect();
            let mut worst: f64 = 0.0;
            let mut checked = 0;
            let rec = &r.record;
            for i in 0..r.samples() {
                let h = rec.scalars(i).zmp_plane_z;
                let (mut n, mut fz) = (0.0, 0.0);
                for p in &names {
                    let k = rec.points.iter().position(|q| q == p).expect("contact point");
                    let [x, z, fx, f] = rec.contact(i, k);
                    // Moment about the point (0, h) of the ground plane's origin, about +y: (z − h) f_x − x f_z.
                    n += (z - h) * fx - x * f;
                    fz += f;
                }
                if fz <= 1.0 {
                    continue;
                }
                let cop = -n / fz;
                let zm = rec.scalars(i).zmp_momentum_x;
                worst = worst.max((cop - zm).abs());
                checked += 1;
            }
            assert!(
                checked + 5 > r.samples(),
                "{}: only {checked} of {} samples with contact",
                c.name,
                r.samples()
            );
            assert!(worst < 1e-6, "{} {}: ZMP mismatch {worst:e} m", c.name, r.summary.label);
            assert!(r.summary.invariants.max_zmp_difference < 1e-6);
        }
    }
}

/// The time series is sampled at ≥ 100 Hz with the DRMSI on the current contact state at every sample, the
/// surface-contact DRMSI is reported, the `--set` override reached the terrain (0.02 m rises), and different
/// gain sets give different (but all finite) head errors and DRMSI.
#[test]
fn outputs_sample_drmsi_and_echo_overrides() {
    for c in cases() {
        for r in &c.runs {
            let s = &r.summary;
            assert!(s.output_rate >= 100.0);
            let n = r.samples();
            let expected = (s.duration_simulated * s.output_rate) as usize;
            assert!(n >= expected, "{n} samples < {expected}");
            let finite = (0..n).filter(|&i| r.record.scalars(i).drmsi.is_finite()).count();
            assert!(
                finite as f64 > 0.95 * n as f64,
                "{}: DRMSI finite at {finite}/{n} samples",
                c.name
            );
            assert!(s.drmsi.surface_contact.count > 100 && s.drmsi.surface_contact.mean > 0.0);
            assert!(s.drmsi.surface_contact_by_step.len() >= 6);
            assert!(s.head_error_rms.is_finite() && s.head_error_max >= s.head_error_rms);
        }
        let heads: Vec<f64> = c.runs.iter().map(|r| r.summary.head_error_rms).collect();
        assert!(heads[0] != heads[2], "the gain has no effect: {heads:?}");
    }
    let low = &cases()[2];
    assert_eq!(low.problem.overrides, vec!["terrain.rise=0.02".to_string()]);
    let zs: Vec<f64> = low.plan.footsteps.iter().map(|f| f.z).collect();
    let top = zs.iter().cloned().fold(0.0, f64::max);
    assert!((top - 0.06).abs() < 1e-12, "top tread at {top} m, expected 3 × 0.02");
}

/// A robot without joint torques collapses: the fall is detected (head low or a non-foot body on the ground),
/// reported with its time and reason in the summary and the events, and the run stops there.
#[test]
fn a_collapse_is_detected_as_a_fall() {
    let pb = load(
        "even.json",
        &[
            "simulation.control.feedforward=none",
            "simulation.control.leg=[0,0]",
            "simulation.control.trunk=[0,0]",
            "simulation.control.torque_limits=false",
        ],
    );
    let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
    let r = walk::run(&pb.walk_inputs(), &plan, [20.0, 290.0, 1050.0], &mut |_, _| {}).unwrap();
    let s = &r.summary;
    eprintln!(
        "collapse: fell at {:?} ({:?}), {} steps",
        s.fall_time, s.fall_reason, s.steps_completed
    );
    assert!(s.fell);
    let t = s.fall_time.unwrap();
    assert!(t > 0.0 && t < 2.0, "fell at {t}");
    assert!(
        (s.duration_simulated - t).abs() < 1e-9,
        "the run did not stop at the fall"
    );
    assert_eq!(s.steps_completed, 0);
    let fall = r.events.iter().find(|e| e.kind == EventKind::Fall).unwrap();
    assert_eq!(Some(fall.t), s.fall_time);
    assert_eq!(fall.reason, s.fall_reason);
}
