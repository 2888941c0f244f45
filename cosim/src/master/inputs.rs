//! The inputs a slave takes before each of its steps, set in as few calls as FMI allows.
//!
//! Before a step the master sets every connected and every signal-driven input of the slave
//! that steps. FMI's set functions take many value references at once, so the scalar inputs
//! of one type go in one call: for our closed loop that is one fmi2SetReal of `theta` and
//! `theta_ref` into the controller where there were two calls, and the same into the plant.
//! libcosim batches its sets the same way. The values an FMU sees before its step are the
//! same, in the same order (connections first, then stimuli, as the system lists them).
//!
//! What cannot be batched keeps a call of its own: an array input (its values are one call
//! already), a String or Binary input, and a connection that transforms or converts its value
//! (it goes through [`exchange::set_carried`], which does both).
//!
//! A failure of a batched call names every input of the batch, since FMI does not say which
//! value the FMU refused.

use fmi_import::{Failure, FailureKind, Slave, SlaveResult};

use crate::system::{Array, System, ValueType};
use crate::value::copy_types;

use super::exchange::{self, FromSignal};

/// Where an input's value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Source {
    /// Connection `j` of the system, from its output's value as last read.
    Connection(usize),
    /// Stimulus `d` of the system, at the step's time.
    Stimulus(usize),
}

/// Scalar inputs of one type of one slave, set in one call.
struct Batch {
    vrs: Vec<u32>,
    sources: Vec<Source>,
    /// The values of the call, of the inputs' type.
    buffer: Array,
}

/// The inputs of one slave.
pub(super) struct SlaveInputs {
    /// The connections into this slave, whose outputs Gauss-Seidel reads before it steps.
    pub(super) connections: Vec<usize>,
    batches: Vec<Batch>,
    /// Inputs set one call each.
    singles: Vec<Source>,
}

/// Whether a scalar of type `ty` can be part of a batch: a number or a Boolean.
fn batchable(ty: ValueType) -> bool {
    !matches!(ty, ValueType::String | ValueType::Binary)
}

impl SlaveInputs {
    /// The inputs of every instance of `system`, indexed by instance.
    pub(super) fn of(system: &System) -> Vec<SlaveInputs> {
        (0..system.instances.len())
            .map(|i| SlaveInputs::of_instance(system, i))
            .collect()
    }

    fn of_instance(system: &System, i: usize) -> SlaveInputs {
        let mut inputs = SlaveInputs {
            connections: Vec::new(),
            batches: Vec::new(),
            singles: Vec::new(),
        };
        let connections = system.connections.iter().enumerate();
        let connected = connections
            .filter(|(_, c)| c.to.instance == i)
            .map(|(j, c)| {
                let scalar = c.to.elements().is_none() && c.passes_unchanged();
                (Source::Connection(j), &c.to, scalar)
            });
        let stimuli = system.stimuli.iter().enumerate();
        let driven = stimuli
            .filter(|(_, s)| s.port.instance == i)
            .map(|(d, s)| (Source::Stimulus(d), &s.port, s.port.elements().is_none()));
        for (source, port, scalar) in connected.chain(driven) {
            if let Source::Connection(j) = source {
                inputs.connections.push(j);
            }
            if !(scalar && batchable(port.ty)) {
                inputs.singles.push(source);
                continue;
            }
            match inputs
                .batches
                .iter_mut()
                .find(|b| b.buffer.value_type() == port.ty)
            {
                Some(b) => {
                    b.vrs.push(port.vr);
                    b.sources.push(source);
                }
                None => inputs.batches.push(Batch {
                    vrs: vec![port.vr],
                    sources: vec![source],
                    buffer: Array::zeros(port.ty, 0),
                }),
            }
        }
        for b in &mut inputs.batches {
            b.buffer = Array::zeros(b.buffer.value_type(), b.vrs.len());
        }
        inputs
    }
}

macro_rules! fill_functions {
    ($($v:ident $t:ty, $get:ident $set:ident;)*) => {
        /// Fills `batch`'s values from their sources at time `t` and sets them in one call.
        fn set_batch(
            slave: &mut dyn Slave,
            system: &System,
            carried: &[crate::system::Value],
            batch: &mut Batch,
            t: f64,
        ) -> SlaveResult {
            use crate::system::Value;
            match &mut batch.buffer {
                $(Array::$v(values) => {
                    for (x, source) in values.iter_mut().zip(&batch.sources) {
                        *x = match *source {
                            Source::Connection(j) => match &carried[j] {
                                Value::$v(v) => *v,
                                // A batch holds only connections that pass their output's
                                // value unchanged, read into a value of the batch's type:
                                // not reached.
                                other => {
                                    return Err(mismatch(other.value_type(), ValueType::$v))
                                }
                            },
                            Source::Stimulus(d) => {
                                <$t>::from_signal(system.stimuli[d].signal.value(t))
                            }
                        };
                    }
                    slave.$set(&batch.vrs, values)
                })*
                // Never batched (`batchable`): not reached.
                Array::String(_) => Err(mismatch(ValueType::String, ValueType::String)),
                Array::Binary(_) => Err(mismatch(ValueType::Binary, ValueType::Binary)),
            }
        }
    };
}

copy_types!(fill_functions);

/// The failure of a batch that holds a value it cannot: a fault of the master, reported as
/// an error of the call rather than a panic.
#[cold]
fn mismatch(value: ValueType, batch: ValueType) -> Failure {
    Failure {
        kind: FailureKind::Error,
        message: format!("the master put a {value} value into a batch of {batch} inputs"),
    }
}

/// The label of a set of inputs from `sources` in a failure: `Set` for connected inputs,
/// `Set (stimulus)` for driven ones, `Set (inputs)` for both.
fn label(sources: &[Source]) -> &'static str {
    let connections = sources
        .iter()
        .filter(|s| matches!(s, Source::Connection(_)))
        .count();
    match connections {
        n if n == sources.len() => "Set",
        0 => "Set (stimulus)",
        _ => "Set (inputs)",
    }
}

/// The inputs named in a failure of a batched call: `controller.theta, controller.theta_ref`.
fn names(system: &System, sources: &[Source]) -> String {
    sources
        .iter()
        .map(|s| match *s {
            Source::Connection(j) => system.connections[j].to.name.as_str(),
            Source::Stimulus(d) => system.stimuli[d].port.name.as_str(),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Sets every input of `slave` at time `t`, from the connections' carried values and the
/// stimuli. A failure gives the call's label and the failure, whose message names the
/// inputs of a batch of more than one.
pub(super) fn set_inputs(
    slave: &mut dyn Slave,
    system: &System,
    carried: &[crate::system::Value],
    inputs: &mut SlaveInputs,
    t: f64,
) -> Result<(), (&'static str, Failure)> {
    for batch in &mut inputs.batches {
        if let Err(mut f) = set_batch(slave, system, carried, batch, t) {
            if batch.sources.len() > 1 {
                f.message = format!(
                    "setting {} in one call: {}",
                    names(system, &batch.sources),
                    f.message
                );
            }
            return Err((label(&batch.sources), f));
        }
    }
    for &source in &inputs.singles {
        let r = match source {
            Source::Connection(j) => {
                exchange::set_carried(slave, &system.connections[j], &carried[j])
            }
            Source::Stimulus(d) => {
                let s = &system.stimuli[d];
                let v = exchange::signal_value(s.port.ty, s.signal.value(t));
                exchange::set(slave, s.port.vr, &v)
            }
        };
        r.map_err(|f| (label(&[source]), f))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_signal_converts_as_numpy_casts() {
        assert_eq!(i8::from_signal(300.0), 127);
        assert_eq!(i32::from_signal(-2.7), -2);
        assert_eq!(u8::from_signal(f64::NAN), 0);
        assert!(bool::from_signal(0.5));
        assert!(!bool::from_signal(0.0));
        assert_eq!(f32::from_signal(0.1), 0.1f32);
    }

    #[test]
    fn labels_say_what_was_set() {
        use Source::*;
        assert_eq!(label(&[Connection(0)]), "Set");
        assert_eq!(label(&[Stimulus(0), Stimulus(1)]), "Set (stimulus)");
        assert_eq!(label(&[Connection(1), Stimulus(0)]), "Set (inputs)");
    }
}
