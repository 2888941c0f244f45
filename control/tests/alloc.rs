//! The real-time paths allocate nothing: `Controller::step`, `retune`, `output`, `reset`,
//! `save_state` and `load_state`, counted by a global allocator that only this test binary uses.

use alloc_count::allocations;
use fsic::controller::{Controller, ControllerParams, QMode};

// The allocator that counts (per thread, so the harness's threads do not disturb it; its own
// test shows that it sees allocations).
#[global_allocator]
static ALLOCATOR: alloc_count::Counting = alloc_count::Counting;

#[test]
fn step_retune_and_state_do_not_allocate() {
    for mode in [
        QMode::None,
        QMode::Conventional,
        QMode::ImpedanceShaping,
        QMode::Fspac,
    ] {
        let base = ControllerParams {
            q_mode: mode,
            ..ControllerParams::default()
        };
        let tuned = ControllerParams {
            kp: 4.0,
            kd: 0.8,
            tau_q: base.tau_q * 1.3,
            tau_l: base.tau_l * 0.9,
            tau_u: base.tau_u * 1.1,
            tau_qi: base.tau_qi * 1.2,
            tau_qo: base.tau_qo * 0.8,
            fspac_a: base.fspac_a * 0.5,
            tau_f: base.tau_f * 2.0,
            tau_v: 2e-3,
            feedforward: false,
            ..base
        };
        let mut ctl = Controller::new(&base).unwrap();
        let mut saved = [0.0f64; Controller::STATE_LEN];
        let before = allocations();
        let mut sum = 0.0;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let out = ctl.step(0.5 * (2.0 * t).sin(), 0.45 * (2.0 * t - 0.1).sin());
            sum += out.tau + ctl.output().d_hat;
            if k % 500 == 250 {
                ctl.retune(if k % 1000 == 250 { &tuned } else { &base })
                    .unwrap();
            }
            if k == 1200 {
                ctl.save_state(&mut saved).unwrap();
            }
            if k == 1800 {
                ctl.load_state(&saved).unwrap();
            }
            if k == 2500 {
                ctl.reset();
            }
        }
        // A refused retune does not allocate either.
        let bad = ControllerParams {
            tau_q: -1.0,
            ..base
        };
        assert!(ctl.retune(&bad).is_err());
        let after = allocations();
        assert!(sum.is_finite());
        assert_eq!(
            after - before,
            0,
            "{mode:?}: {} allocations",
            after - before
        );
    }
}
