//! The step / state interface: parameter refusals naming the parameter, the substep count,
//! refusals that change nothing, divergence at the last good substep, bit-identical save and
//! restore, reset, and the stiffness bound on the substep, for both integrators of model 1
//! (the adaptive default, and the fixed-step RK4 where a test is about its substeps).

mod common;

use common::{chirp, pulse, H};
use joint::{
    Integrator, ParamError, ParamSet, Plant, PlantModel, PlantParams, StateError, StepError,
    StepOutcome, StepWork, MAX_STATE_LEN, MAX_SUBSTEPS, RK4_STABLE_RADIUS,
};
use param_table::Value;

fn two_inertia() -> PlantParams {
    PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    }
}

/// Model 1 on the fixed-step RK4.
fn rk4() -> PlantParams {
    PlantParams {
        integrator: Integrator::FixedRk4,
        ..two_inertia()
    }
}

/// The adaptive integrator's step cap: `0.95/spring`, the spring half of the rate bound (the
/// stability bound of the belt's oscillation, recomputed here from the documented formula).
fn adaptive_cap(p: &PlantParams) -> f64 {
    let inv_jr = 1.0 / p.j_m + 1.0 / p.j_l;
    let spring = (2.0 * p.k_belt * inv_jr).sqrt();
    0.95 / spring
}

fn saved(plant: &Plant) -> Vec<f64> {
    let mut s = vec![0.0; plant.state_len()];
    plant.save_state(&mut s).unwrap();
    s
}

fn bits(plant: &Plant) -> Vec<u64> {
    let o = plant.outputs();
    let mut b: Vec<u64> = saved(plant).iter().map(|v| v.to_bits()).collect();
    b.extend(
        [
            o.theta,
            o.omega,
            o.theta_link,
            o.omega_link,
            o.tau_belt,
            o.tau_motor,
            o.tau_friction,
        ]
        .map(f64::to_bits),
    );
    b
}

#[test]
fn defaults_are_valid_in_both_models() {
    PlantParams::default().validate().unwrap();
    two_inertia().validate().unwrap();
    assert_eq!(PlantParams::default().model, PlantModel::RigidLinear);
}

/// Each refused value is refused with the FMU name of its parameter, in the message too.
#[test]
fn refusals_name_the_parameter() {
    type Edit = fn(&mut PlantParams);
    let rigid: &[(&str, Edit)] = &[
        ("J", |p| p.j = 0.0),
        ("J", |p| p.j = -1.0),
        ("B", |p| p.b = -1e-9),
    ];
    let two: &[(&str, Edit)] = &[
        ("J_m", |p| p.j_m = 0.0),
        ("J_l", |p| p.j_l = -0.1),
        ("B_m", |p| p.b_m = -1e-3),
        ("B_l", |p| p.b_l = -1e-3),
        ("k_belt", |p| p.k_belt = -1.0),
        ("c_belt", |p| p.c_belt = -0.1),
        ("backlash", |p| p.backlash = -1e-4),
        ("Fc_m", |p| p.fc_m = -0.01),
        ("Fc_l", |p| p.fc_l = -0.01),
        ("Fs_ratio", |p| p.fs_ratio = -0.5),
        ("v_s", |p| p.v_s = 0.0),
        ("eps", |p| p.eps = 0.0),
        ("tau_sat", |p| p.tau_sat = -1.0),
        ("droop", |p| p.droop = 1.0 / 3.0),
        ("droop", |p| p.droop = -0.01),
        ("tau_cur", |p| p.tau_cur = 0.0),
        ("counts", |p| p.counts = -1),
        ("h_max", |p| p.h_max = 0.0),
        ("tol", |p| p.tol = 0.0),
        ("tol", |p| p.tol = -1e-9),
        // A rate bound that overflows: no substep can integrate it.
        ("k_belt", |p| {
            p.k_belt = 1e300;
            p.j_m = 1e-300;
        }),
    ];
    for (base, cases) in [(PlantParams::default(), rigid), (two_inertia(), two)] {
        for (name, edit) in cases {
            let mut p = base;
            edit(&mut p);
            let err = p.validate().unwrap_err();
            assert_eq!(err.name(), *name, "{err}");
            assert!(err.to_string().contains(name), "{err}");
            assert_eq!(Plant::new(&p).unwrap_err(), err);
        }
    }
}

/// A NaN or an infinity in any real parameter is refused by name, whatever the model.
#[test]
fn non_finite_parameters_are_refused_by_name() {
    let reals: Vec<_> = PlantParams::TABLE
        .iter()
        .filter(|p| matches!(p.field, param_table::Field::Real { .. }))
        .collect();
    assert_eq!(reals.len(), 22);
    for model in [PlantModel::RigidLinear, PlantModel::TwoInertia] {
        for param in &reals {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut p = PlantParams {
                    model,
                    ..PlantParams::default()
                };
                param.set(&mut p, Value::Real(bad)).unwrap();
                match p.validate() {
                    Err(ParamError::Range(e)) => {
                        assert_eq!((e.name, e.rule), (param.name, param_table::Rule::Finite))
                    }
                    other => panic!("{} = {bad}: {other:?}", param.name),
                }
            }
        }
    }
}

/// Every range holds whatever the model, as the FMU's `min`/`max` do: the rigid model refuses
/// a bad two-inertia parameter and the other way round. `Fs_ratio` below 1 is allowed.
#[test]
fn every_range_holds_in_both_models() {
    let rigid = PlantParams::default();
    for (name, bad) in [
        ("J_m", PlantParams { j_m: -1.0, ..rigid }),
        (
            "droop",
            PlantParams {
                droop: 5.0,
                ..rigid
            },
        ),
        (
            "h_max",
            PlantParams {
                h_max: 0.0,
                ..rigid
            },
        ),
    ] {
        assert_eq!(bad.validate().unwrap_err().name(), name);
    }
    for (name, bad) in [
        (
            "J",
            PlantParams {
                j: -1.0,
                ..two_inertia()
            },
        ),
        (
            "B",
            PlantParams {
                b: -1.0,
                ..two_inertia()
            },
        ),
    ] {
        assert_eq!(bad.validate().unwrap_err().name(), name);
    }
    let two = PlantParams {
        fs_ratio: 0.5,
        counts: 0,
        ..two_inertia()
    };
    two.validate().unwrap();
}

#[test]
fn model_numbers_convert_both_ways() {
    assert_eq!(PlantModel::try_from(0).unwrap(), PlantModel::RigidLinear);
    assert_eq!(PlantModel::try_from(1).unwrap(), PlantModel::TwoInertia);
    let err = PlantModel::try_from(2).unwrap_err();
    assert_eq!(err, joint::ModelError(2));
    let mut p = PlantParams::default();
    let model = PlantParams::param("model").unwrap();
    let refused = model.set(&mut p, Value::Integer(2)).unwrap_err();
    assert_eq!(refused.name, "model");
    assert_eq!(p, PlantParams::default(), "a refused value changes nothing");
    assert_eq!(i32::from(PlantModel::TwoInertia), 1);

    assert_eq!(Integrator::try_from(0), Ok(Integrator::FixedRk4));
    assert_eq!(Integrator::try_from(1), Ok(Integrator::Adaptive));
    assert_eq!(Integrator::try_from(2), Err(joint::IntegratorError(2)));
    assert_eq!(i32::from(Integrator::Adaptive), 1);
    assert_eq!(PlantParams::default().integrator, Integrator::Adaptive);
    let integrator = PlantParams::param("integrator").unwrap();
    let refused = integrator.set(&mut p, Value::Integer(-1)).unwrap_err();
    assert_eq!(refused.name, "integrator");
    assert_eq!(p, PlantParams::default(), "a refused value changes nothing");
}

/// `n = ceil(H/h_max - 1e-9)`: the last bits of `H` do not change `n` (fixed-step RK4). The
/// adaptive integrator's largest step is its stability cap, and the count it reports is the
/// least number of steps a communication step takes.
#[test]
fn substep_count_ignores_the_last_bits_of_the_step() {
    let adaptive = Plant::new(&two_inertia()).unwrap();
    let cap = adaptive_cap(&two_inertia());
    assert!((adaptive.max_substep() / cap - 1.0).abs() < 1e-12, "{cap}");
    assert!((7.0e-4..7.1e-4).contains(&cap), "{cap}");
    assert_eq!(
        adaptive.substeps_for(1e-3).unwrap(),
        (1e-3 / adaptive.max_substep()).ceil() as u64
    );
    let plant = Plant::new(&rk4()).unwrap();
    assert_eq!(plant.max_substep(), 1e-5);
    assert_eq!(plant.substeps_for(1e-3).unwrap(), 100);
    assert_eq!(plant.substeps_for(1e-3 * (1.0 + 1e-12)).unwrap(), 100);
    assert_eq!(plant.substeps_for(1e-3 * (1.0 - 1e-12)).unwrap(), 100);
    assert_eq!(plant.substeps_for(0.3 - 0.2).unwrap(), 10_000);
    assert_eq!(plant.substeps_for(1.5e-5).unwrap(), 2);
    assert_eq!(plant.substeps_for(1e-12).unwrap(), 1);
    assert_eq!(plant.substeps_for(100.0).unwrap(), MAX_SUBSTEPS);
}

/// Refused steps change nothing.
#[test]
fn refused_steps_change_nothing() {
    for p in [PlantParams::default(), two_inertia(), rk4()] {
        let mut plant = Plant::new(&p).unwrap();
        for k in 0..50 {
            plant.step(H, chirp(k as f64 * H), 0.1).unwrap();
        }
        let before = bits(&plant);
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                plant.step(h, 0.1, 0.0),
                Err(StepError::InvalidStepSize { .. })
            ));
        }
        for (tau, tau_ext, name) in [(f64::NAN, 0.0, "tau"), (0.0, f64::NEG_INFINITY, "tau_ext")] {
            match plant.step(H, tau, tau_ext) {
                Err(StepError::NonFiniteInput { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{other:?}"),
            }
        }
        if p.model == PlantModel::TwoInertia && p.integrator == Integrator::Adaptive {
            // At least h/h_cap steps: 10^4 s needs more than 10^7.
            match plant.step(1e4, 0.1, 0.0) {
                Err(StepError::TooManySubsteps { needed, limit }) => {
                    assert_eq!(needed, (1e4 / plant.max_substep()).ceil() as u64);
                    assert_eq!(limit, MAX_SUBSTEPS);
                }
                other => panic!("{other:?}"),
            }
            match plant.step(1e300, 0.1, 0.0) {
                Err(StepError::TooManySubsteps { needed, .. }) => assert_eq!(needed, u64::MAX),
                other => panic!("{other:?}"),
            }
        }
        if p.model == PlantModel::TwoInertia && p.integrator == Integrator::FixedRk4 {
            let err = plant.step(101.0, 0.1, 0.0).unwrap_err();
            assert_eq!(
                err,
                StepError::TooManySubsteps {
                    needed: 10_100_000,
                    limit: MAX_SUBSTEPS
                }
            );
            assert!(err.to_string().contains("10100000"), "{err}");
            match plant.step(1e300, 0.1, 0.0) {
                Err(StepError::TooManySubsteps { needed, .. }) => assert_eq!(needed, u64::MAX),
                other => panic!("{other:?}"),
            }
        }
        assert_eq!(bits(&plant), before);
    }
}

/// An input so large that the very first substep overflows: nothing is integrated and the
/// plant keeps its finite state.
#[test]
fn overflow_in_the_first_substep_advances_nothing() {
    for (p, tau, tau_ext) in [
        (two_inertia(), 0.0, 1e308),
        (rk4(), 0.0, 1e308),
        (PlantParams::default(), f64::MAX, f64::MAX),
    ] {
        let mut plant = Plant::new(&p).unwrap();
        plant.step(H, 0.2, 0.0).unwrap();
        let before = bits(&plant);
        assert_eq!(
            plant.step(H, tau, tau_ext).unwrap(),
            StepOutcome::Diverged { advanced: 0.0 }
        );
        assert_eq!(bits(&plant), before);
        // The plant is still usable.
        assert_eq!(plant.step(H, 0.0, 0.0).unwrap(), StepOutcome::Completed);
    }
}

/// A state that runs past the largest double inside a step: the plant stops after the last
/// finite substep and reports exactly the time integrated (fixed-step RK4).
#[test]
fn divergence_stops_at_the_last_good_substep() {
    let mut plant = Plant::new(&rk4()).unwrap();
    // Both inertias at 1e300 rad/s, 2.5 substeps' travel below the largest double: substeps 1
    // and 2 stay finite, substep 3 overflows the angle.
    let omega = 1e300;
    let theta = f64::MAX - 2.5 * 1e-5 * omega;
    plant
        .load_state(&[theta, omega, theta, omega, 0.0, 0.0])
        .unwrap();
    let hs = H / 100.0;
    assert_eq!(
        plant.step(H, 0.0, 0.0).unwrap(),
        StepOutcome::Diverged { advanced: 2.0 * hs }
    );
    let s = saved(&plant);
    assert!(s.iter().all(|v| v.is_finite()), "{s:?}");
    assert!(s[0] > theta && s[2] > theta);
    let o = plant.outputs();
    assert!(o.theta.is_finite());
    // Continuing from there diverges at once: no time is integrated.
    assert_eq!(
        plant.step(H, 0.0, 0.0).unwrap(),
        StepOutcome::Diverged { advanced: 0.0 }
    );
}

/// `step_counted` is `step` with its count of steps: the same state to the bit; the fixed-step
/// RK4's 100 substeps a step (2 before the divergence above), model 0's one exact step, and the
/// adaptive integrator's steps, at least the cap's count each step, with rejections and cuts
/// at events over the chirp, and more of them at a tighter `tol`.
#[test]
fn counted_steps_are_the_steps_taken() {
    let work = |p: PlantParams| {
        let mut plant = Plant::new(&p).unwrap();
        let mut twin = plant.clone();
        let least = plant.substeps_for(H).unwrap();
        let mut total = StepWork::default();
        for k in 0..3000u64 {
            let (tau, tau_ext) = (chirp(k as f64 * H), pulse(k));
            let (outcome, w) = plant.step_counted(H, tau, tau_ext).unwrap();
            assert_eq!(outcome, twin.step(H, tau, tau_ext).unwrap());
            assert_eq!(bits(&plant), bits(&twin), "step {k}");
            assert!(w.accepted >= least, "step {k}: {w:?}");
            total += w;
        }
        assert_eq!(
            total.attempted(),
            total.accepted + total.rejected + total.cut
        );
        total
    };
    let exact = work(PlantParams::default());
    assert_eq!(
        exact,
        StepWork {
            accepted: 3000,
            rejected: 0,
            cut: 0
        }
    );
    let rk4_work = work(rk4());
    assert_eq!(rk4_work.accepted, 300_000);
    assert_eq!(rk4_work.attempted(), 300_000);
    let adaptive = work(two_inertia());
    let tight = work(PlantParams {
        tol: 1e-9,
        ..two_inertia()
    });
    println!("chirp: {adaptive:?} at tol 1e-8, {tight:?} at 1e-9");
    assert!(adaptive.rejected > 0 && adaptive.cut > 0, "{adaptive:?}");
    assert!(adaptive.accepted > 3000, "{adaptive:?}");
    assert!(tight.accepted > adaptive.accepted, "{tight:?} {adaptive:?}");

    let mut plant = Plant::new(&rk4()).unwrap();
    let omega = 1e300;
    let theta = f64::MAX - 2.5 * 1e-5 * omega;
    plant
        .load_state(&[theta, omega, theta, omega, 0.0, 0.0])
        .unwrap();
    let (_, w) = plant.step_counted(H, 0.0, 0.0).unwrap();
    assert_eq!(w.attempted(), 2);
}

/// The same state under the adaptive integrator: it shrinks its step as the angle nears the
/// largest double until an increment no longer changes it (the angle saturates at `f64::MAX`
/// in floating point), and whatever the outcome the state it keeps is finite.
#[test]
fn adaptive_integrator_keeps_the_state_finite_at_the_overflow() {
    let mut plant = Plant::new(&two_inertia()).unwrap();
    let omega = 1e300;
    let theta = f64::MAX - 2.5 * 1e-5 * omega;
    plant
        .load_state(&[theta, omega, theta, omega, 0.0, 0.0])
        .unwrap();
    for _ in 0..3 {
        match plant.step(H, 0.0, 0.0).unwrap() {
            StepOutcome::Completed => {}
            StepOutcome::Diverged { advanced } => assert!((0.0..H).contains(&advanced)),
        }
        let s = saved(&plant);
        assert!(s.iter().all(|v| v.is_finite()), "{s:?}");
        assert!(s[0] > theta && s[2] > theta);
        assert!(plant.outputs().theta.is_finite());
    }
}

/// Save, run on, restore (into the same plant and into a fresh one): the continuation is
/// bit-identical, outputs included.
#[test]
fn restored_state_continues_bit_identically() {
    for p in [PlantParams::default(), two_inertia(), rk4()] {
        let mut plant = Plant::new(&p).unwrap();
        let drive = |plant: &mut Plant, from: u64, to: u64| {
            let mut trace = Vec::new();
            for k in from..to {
                plant.step(H, chirp(k as f64 * H), pulse(k)).unwrap();
                trace.push(bits(plant));
            }
            trace
        };
        drive(&mut plant, 0, 1100);
        let snapshot = saved(&plant);
        assert_eq!(snapshot.len(), plant.state_len());
        assert!(snapshot.len() <= MAX_STATE_LEN);
        let first = drive(&mut plant, 1100, 1400);

        plant.load_state(&snapshot).unwrap();
        assert_eq!(drive(&mut plant, 1100, 1400), first);

        let mut fresh = Plant::new(&p).unwrap();
        fresh.load_state(&snapshot).unwrap();
        assert_eq!(drive(&mut fresh, 1100, 1400), first);
    }
}

#[test]
fn bad_state_vectors_are_refused_and_change_nothing() {
    let mut plant = Plant::new(&two_inertia()).unwrap();
    plant.step(H, 0.3, 0.0).unwrap();
    let before = bits(&plant);
    assert_eq!(
        plant.load_state(&[0.0; 3]).unwrap_err(),
        StateError::Length {
            expected: 6,
            got: 3
        }
    );
    let err = plant
        .load_state(&[0.0, 0.0, 0.0, f64::NAN, 0.0, 1e-4])
        .unwrap_err();
    assert!(matches!(
        err,
        StateError::NotFinite {
            index: 3,
            name: "omega_link",
            ..
        }
    ));
    assert!(err.to_string().contains("omega_link"));
    assert_eq!(
        plant.save_state(&mut [0.0; 7]).unwrap_err(),
        StateError::Length {
            expected: 6,
            got: 7
        }
    );
    let err = plant
        .load_state(&[0.0, 0.0, 0.0, 0.0, 0.0, f64::INFINITY])
        .unwrap_err();
    assert!(matches!(
        err,
        StateError::NotFinite {
            index: 5,
            name: "h_next",
            ..
        }
    ));
    assert_eq!(bits(&plant), before);

    let rigid = Plant::new(&PlantParams::default()).unwrap();
    assert_eq!(rigid.state_len(), 3);
    assert_eq!(rigid.state_names(), ["theta", "omega", "tau_motor"]);
}

/// Start state from `theta0`, `omega0`, `delta0`; reset returns to it and replays identically.
#[test]
fn start_state_and_reset() {
    let p = PlantParams {
        theta0: 0.3,
        omega0: -0.5,
        delta0: 2e-3,
        counts: 0,
        ..two_inertia()
    };
    let mut plant = Plant::new(&p).unwrap();
    assert_eq!(saved(&plant), [0.3, -0.5, 0.3 - 2e-3, -0.5, 0.0, 0.0]);
    let o = plant.outputs();
    assert_eq!((o.theta, o.theta_link, o.tau_motor), (0.3, 0.3 - 2e-3, 0.0));
    let start = bits(&plant);
    let run = |plant: &mut Plant| {
        (0..200u64)
            .map(|k| {
                plant.step(H, chirp(k as f64 * H), 0.0).unwrap();
                bits(plant)
            })
            .collect::<Vec<_>>()
    };
    let first = run(&mut plant);
    assert_ne!(bits(&plant), start);
    plant.reset();
    assert_eq!(bits(&plant), start);
    assert_eq!(run(&mut plant), first);

    let mut rigid = Plant::new(&PlantParams {
        theta0: 0.3,
        omega0: -0.5,
        ..PlantParams::default()
    })
    .unwrap();
    assert_eq!(saved(&rigid), [0.3, -0.5, 0.0]);
    rigid.step(0.1, 1.0, 0.0).unwrap();
    rigid.reset();
    assert_eq!(saved(&rigid), [0.3, -0.5, 0.0]);
}

/// A lossless belt far stiffer than the default with `h_max` = 1 ms: the substep falls to
/// `2.5/rate_bound` (RK4) or to the cap `0.95/spring` (adaptive), and the energy never grows
/// (either method inside its stability region only damps an undamped mode). A substep of
/// `h_max` here would put `h lambda` near 200 and explode.
#[test]
fn stiff_belt_lowers_the_substep_and_stays_stable() {
    for integrator in [Integrator::FixedRk4, Integrator::Adaptive] {
        stiff_belt_case(integrator);
    }
}

fn stiff_belt_case(integrator: Integrator) {
    let p = PlantParams {
        integrator,
        k_belt: 1e8,
        c_belt: 0.0,
        b_m: 0.0,
        b_l: 0.0,
        fc_m: 0.0,
        fc_l: 0.0,
        backlash: 0.0,
        delta0: 1e-5,
        h_max: 1e-3,
        ..two_inertia()
    };
    let (rate, name, _) = p.rate_bound();
    assert_eq!(name, "k_belt");
    let mut plant = Plant::new(&p).unwrap();
    if integrator == Integrator::FixedRk4 {
        assert_eq!(plant.max_substep(), RK4_STABLE_RADIUS / rate);
    } else {
        assert!((plant.max_substep() / adaptive_cap(&p) - 1.0).abs() < 1e-12);
    }
    assert!(plant.substeps_for(H).unwrap() > 1);
    let energy = |s: &[f64]| {
        let d = s[0] - s[2];
        0.5 * (p.j_m * s[1] * s[1] + p.j_l * s[3] * s[3] + p.k_belt * d * d)
    };
    let e0 = energy(&saved(&plant));
    for _ in 0..100 {
        assert_eq!(plant.step(H, 0.0, 0.0).unwrap(), StepOutcome::Completed);
        let e = energy(&saved(&plant));
        assert!(
            e.is_finite() && e <= e0 * (1.0 + 1e-12),
            "{integrator:?}: energy {e} > {e0}"
        );
    }
}

/// The same stiff belt with the default losses, backlash and the accuracy input: every step
/// completes and the motion agrees with an RK4 at a tenth of its stability substep to 1e-4 of
/// its size, under both integrators.
#[test]
fn stiff_belt_with_the_default_losses_tracks_a_finer_substep() {
    let base = PlantParams {
        k_belt: 1e8,
        c_belt: 1.0,
        h_max: 1e-3,
        ..rk4()
    };
    for integrator in [Integrator::FixedRk4, Integrator::Adaptive] {
        stiff_lossy_case(&PlantParams { integrator, ..base });
    }
}

fn stiff_lossy_case(p: &PlantParams) {
    let p = *p;
    let mut plant = Plant::new(&p).unwrap();
    let rk4_sub = Plant::new(&PlantParams {
        integrator: Integrator::FixedRk4,
        ..p
    })
    .unwrap()
    .max_substep();
    let mut fine = Plant::new(&PlantParams {
        integrator: Integrator::FixedRk4,
        h_max: rk4_sub / 10.0,
        ..p
    })
    .unwrap();
    let (mut worst, mut travel) = (0.0f64, 0.0f64);
    for k in 0..300u64 {
        let (tau, tau_ext) = (chirp(k as f64 * H), pulse(k));
        assert_eq!(plant.step(H, tau, tau_ext).unwrap(), StepOutcome::Completed);
        fine.step(H, tau, tau_ext).unwrap();
        let x = plant.outputs().theta_link;
        worst = worst.max((x - fine.outputs().theta_link).abs());
        travel = travel.max(x.abs());
    }
    println!(
        "stiff belt, {:?}: deviation {worst:.3e} rad over {travel:.3e} rad of travel",
        p.integrator
    );
    assert!(travel > 1e-2, "the joint must move: {travel}");
    assert!(worst < 1e-4 * travel, "deviation {worst:e} rad");
}

/// The current lag is solved exactly, so a current loop far faster than any substep neither
/// shrinks the substep nor upsets the integration: the motor torque equals the command after
/// one step.
#[test]
fn fast_current_loop_costs_nothing() {
    let p = PlantParams {
        tau_cur: 1e-12,
        droop: 0.0,
        ..two_inertia()
    };
    let fixed = Plant::new(&PlantParams {
        integrator: Integrator::FixedRk4,
        ..p
    })
    .unwrap();
    assert_eq!(fixed.max_substep(), p.h_max);
    let mut plant = Plant::new(&p).unwrap();
    let default_cap = Plant::new(&two_inertia()).unwrap().max_substep();
    assert_eq!(plant.max_substep(), default_cap);
    plant.step(H, 0.7, 0.0).unwrap();
    assert_eq!(plant.outputs().tau_motor, 0.7);
}

/// The friction slope sets the bound when the belt is soft: halving `eps` halves the RK4's
/// substep. The adaptive integrator's cap stays the belt's (the friction's slope bounds its
/// steps only near zero velocity, or not at all where friction holds the joint), and with a
/// friction 100 times as steep as the default it still tracks an RK4 at a tenth of its
/// substep.
#[test]
fn steep_friction_lowers_the_substep() {
    let p = PlantParams {
        eps: 1e-7,
        ..two_inertia()
    };
    let (rate, name, _) = p.rate_bound();
    assert_eq!(name, "Fc_l");
    let plant = Plant::new(&PlantParams {
        integrator: Integrator::FixedRk4,
        ..p
    })
    .unwrap();
    assert_eq!(plant.max_substep(), RK4_STABLE_RADIUS / rate);
    let half = Plant::new(&PlantParams {
        integrator: Integrator::FixedRk4,
        eps: 0.5e-7,
        ..p
    })
    .unwrap();
    let ratio = plant.max_substep() / half.max_substep();
    assert!((ratio - 2.0).abs() < 1e-3, "{ratio}");
    let adaptive = Plant::new(&p).unwrap();
    assert!((adaptive.max_substep() / adaptive_cap(&p) - 1.0).abs() < 1e-12);
    stiff_lossy_case(&PlantParams {
        eps: 1e-5,
        ..two_inertia()
    });
}
