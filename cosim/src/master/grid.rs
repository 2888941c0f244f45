//! The communication points of a run.
//!
//! [`Grid::Fixed`]: `t_k = t_0 + k H` from an integer step counter, never from a running sum
//! (which drifts by `k` roundings), and every step is called with the same `H`.
//! [`Grid::Fmpy`] reproduces `fmpy simulate`: the same regular points, but each step is passed
//! as `t_{k+1} - t_k` (which differs from `H` in its last bits), the last step may be clipped
//! to the stop time, and input discontinuities become extra points when the FMU can handle a
//! variable step.
//!
//! A grid whose step floating point cannot resolve is refused before the run
//! ([`check_resolution`]): from `t_0 = 1e15`, 1001 points `1e-3` apart have only 9 distinct
//! values.

use crate::recorder::Num;
use crate::signal::isclose;

use super::MasterError;

/// The communication points.
#[derive(Debug, Clone, PartialEq)]
pub enum Grid {
    /// `t_k = start + k step` for `k = 0..=steps`, every step called with `step`.
    Fixed { step: f64, steps: u64 },
    /// `fmpy simulate`'s co-simulation loop: regular points `start + n interval`, each step
    /// `t_next - t`; points in `events` (input discontinuities) are inserted when
    /// `variable_step` (canHandleVariableCommunicationStepSize), and then the last step is
    /// clipped to `stop`; without it the run ends at the last regular point not past `stop`.
    Fmpy {
        interval: f64,
        stop: f64,
        events: Vec<f64>,
        variable_step: bool,
    },
}

impl Grid {
    /// The steps a run from `start` makes (for the fmpy grid, an upper bound), after checking
    /// the step.
    pub(super) fn steps(&self, start: f64) -> Result<u64, MasterError> {
        match self {
            Grid::Fixed { step, steps } => {
                if !(step.is_finite() && *step > 0.0) {
                    return Err(MasterError::Setup(format!(
                        "step {} must be finite and > 0",
                        Num(*step)
                    )));
                }
                Ok(*steps)
            }
            Grid::Fmpy {
                interval,
                stop,
                events,
                ..
            } => {
                if !(interval.is_finite() && *interval > 0.0) {
                    return Err(MasterError::Setup(format!(
                        "output interval {} must be finite and > 0",
                        Num(*interval)
                    )));
                }
                let regular = ((stop - start) / interval).ceil().max(0.0);
                // `as` saturates: an absurd count is refused by the limit of steps.
                Ok((regular as u64).saturating_add(events.len() as u64))
            }
        }
    }

    /// Refuses a grid from `start` (to at least `stop`) that floating point cannot resolve
    /// ([`check_resolution`]).
    pub(super) fn check(&self, start: f64, stop: f64) -> Result<(), MasterError> {
        let (step, end) = match self {
            // A saturated count gives no end: the stop time bounds the grid then.
            Grid::Fixed { step, steps } => (*step, (start + *steps as f64 * step).max(stop)),
            Grid::Fmpy { interval, stop, .. } => (*interval, *stop),
        };
        check_resolution(start, end, step)
    }
}

/// The grid resolution: a step must span at least this many units in the last place of the
/// largest time of the grid, or its points cannot be told apart (nor steps made of equal
/// length) in floating point.
pub const MIN_STEP_ULPS: f64 = 256.0;

/// The distance from `x` (finite, >= 0) to the next larger `f64`.
pub fn ulp(x: f64) -> f64 {
    let x = x.abs();
    f64::from_bits(x.to_bits() + 1) - x
}

/// Refuses a grid from `start` to `end` whose `step` is below [`MIN_STEP_ULPS`] ULP of
/// `max(|start|, |end|)`.
pub fn check_resolution(start: f64, end: f64, step: f64) -> Result<(), MasterError> {
    let largest = start.abs().max(end.abs());
    if !largest.is_finite() {
        return Ok(());
    }
    let least = MIN_STEP_ULPS * ulp(largest);
    if step < least {
        return Err(MasterError::Setup(format!(
            "the time grid from t = {} to t = {} cannot be represented with step {}: the \
             times near {} are {} apart in floating point, and a step must span at least {} \
             of them ({}); use a larger step or a start time nearer 0",
            Num(start),
            Num(end),
            Num(step),
            Num(largest),
            Num(ulp(largest)),
            MIN_STEP_ULPS,
            Num(least)
        )));
    }
    Ok(())
}

/// The step sequence of a run: yields `(t, h, t_next)`.
pub(super) struct Steps<'g> {
    grid: &'g Grid,
    start: f64,
    /// Steps made.
    pub(super) k: u64,
    time: f64,
    /// The fmpy loop's `n_steps`: regular points passed.
    regular: u64,
}

impl Steps<'_> {
    pub(super) fn new(grid: &Grid, start: f64) -> Steps<'_> {
        Steps {
            grid,
            start,
            k: 0,
            time: start,
            regular: 0,
        }
    }

    pub(super) fn next_step(&self) -> Option<(f64, f64, f64)> {
        match self.grid {
            Grid::Fixed { step, steps } => {
                if self.k >= *steps {
                    return None;
                }
                let t = self.start + self.k as f64 * step;
                let next = self.start + (self.k + 1) as f64 * step;
                Some((t, *step, next))
            }
            Grid::Fmpy {
                interval,
                stop,
                events,
                variable_step,
            } => {
                let time = self.time;
                if time > *stop || isclose(time, *stop) {
                    return None;
                }
                let regular = self.start + (self.regular + 1) as f64 * interval;
                let mut next = regular;
                let event = events
                    .iter()
                    .copied()
                    .find(|&e| e > time && !isclose(e, time))
                    .unwrap_or(f64::INFINITY);
                if *variable_step && next > event && !isclose(next, event) {
                    next = event;
                }
                if next > *stop && !isclose(next, *stop) {
                    if *variable_step {
                        next = *stop;
                    } else {
                        return None;
                    }
                }
                Some((time, next - time, next))
            }
        }
    }

    pub(super) fn advance(&mut self, next: f64) {
        self.k += 1;
        self.time = next;
        if let Grid::Fmpy { interval, .. } = self.grid {
            let regular = self.start + (self.regular + 1) as f64 * interval;
            if isclose(next, regular) {
                self.regular += 1;
            }
        }
    }
}
