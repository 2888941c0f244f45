//! FMU states: what fmi2GetFMUstate captures and the byte format of fmi2SerializeFMUstate.
//!
//! A [`Snapshot`] is a clone of everything that defines an instance's future (state-machine
//! state, time, stop time, every value, the model, the last step's status), so a restored
//! instance continues bit-identically.
//!
//! Serialised layout (little endian), version 1:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic [`MAGIC`] |
//! | 4 | format version |
//! | 8 | layout hash: the surface's key, model identifier and variable table (name, type) |
//! | 8 | total length in bytes, including this header and the checksum |
//! | .. | body: state, flags, times, slots (tag + 8 bytes each), model words |
//! | 8 | FNV-1a 64 checksum of everything before it |
//!
//! A buffer of the wrong length, from another model or FMI version, of another format
//! version or with any flipped byte is refused with a message that says which check failed.
//!
//! In memory, a [`Snapshot`] handed out as an FMU state starts with the `#[repr(C)]`
//! [`Header`] (common magic, layout version, kind, tag per model and FMI version), so that a
//! state of another FMU built on this layer, or one saved through another surface, is
//! recognised and refused.

#![forbid(unsafe_code)]

use std::marker::PhantomData;

use crate::header::{fnv1a, fnv1a_from, Header, Object};
use crate::instance::{Instance, LastStep};
use crate::machine::State;
use crate::surface::Surface;
use crate::variable::{Kind, Value, Values};
use crate::{Model, Status};

/// The first eight bytes of every serialised state.
pub const MAGIC: [u8; 8] = *b"FSICFMIS";
/// The current format version.
pub const FORMAT_VERSION: u32 = 1;
/// A captured FMU state of `M`, saved through the surface `S`. `#[repr(C)]` with the
/// [`Header`] first: the surface reads the header through the raw FMU-state pointer before it
/// trusts the rest.
#[repr(C)]
pub struct Snapshot<M: Model, S: Surface> {
    header: Header,
    state: State,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    values: Values,
    /// The model, once initialised.
    model: Option<M>,
    last: LastStep,
    surface: PhantomData<fn() -> S>,
}

// Clone for every `S` (a derive would ask `S: Clone`; the surface is a marker type).
impl<M: Model, S: Surface> Clone for Snapshot<M, S> {
    fn clone(&self) -> Self {
        Snapshot {
            header: self.header,
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            values: self.values.clone(),
            model: self.model.clone(),
            last: self.last,
            surface: PhantomData,
        }
    }
}

impl<M: Model, S: Surface> Snapshot<M, S> {
    pub(crate) fn capture(inst: &Instance<M, S>) -> Self {
        Snapshot {
            header: Header::new::<M, S>(Object::State),
            state: inst.state,
            time: inst.time,
            start_time: inst.start_time,
            stop_time: inst.stop_time,
            values: inst.values.clone(),
            model: inst.model.clone(),
            last: inst.last,
            surface: PhantomData,
        }
    }

    pub(crate) fn update(&mut self, inst: &Instance<M, S>) {
        self.state = inst.state;
        self.time = inst.time;
        self.start_time = inst.start_time;
        self.stop_time = inst.stop_time;
        self.values.copy_from(&inst.values);
        self.model.clone_from(&inst.model);
        self.last = inst.last;
    }

    pub(crate) fn restore(&self, inst: &mut Instance<M, S>) {
        inst.state = self.state;
        inst.time = self.time;
        inst.start_time = self.start_time;
        inst.stop_time = self.stop_time;
        inst.values.copy_from(&self.values);
        inst.model.clone_from(&self.model);
        inst.last = self.last;
    }

    /// The serialised form.
    pub fn serialize(&self) -> Vec<u8> {
        let mut w = Vec::with_capacity(64 + 9 * self.values.len());
        w.extend_from_slice(&MAGIC);
        w.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        w.extend_from_slice(&layout_hash::<M, S>().to_le_bytes());
        w.extend_from_slice(&0u64.to_le_bytes()); // total length, patched below
        w.push(self.state.code());
        w.push(self.model.is_some() as u8);
        w.push(self.last.terminated as u8);
        w.push(self.last.status.code());
        w.push(self.stop_time.is_some() as u8);
        for x in [
            self.time,
            self.start_time,
            self.stop_time.unwrap_or(0.0),
            self.last.last_successful_time,
        ] {
            w.extend_from_slice(&x.to_le_bytes());
        }
        w.extend_from_slice(&(self.values.len() as u32).to_le_bytes());
        for v in self.values.slots() {
            w.push(tag(v));
            let bits = match *v {
                Value::Real(x) => x.to_bits(),
                Value::Integer(i) => i as u32 as u64,
                Value::Boolean(b) => b as u64,
            };
            w.extend_from_slice(&bits.to_le_bytes());
        }
        let n = self.model.as_ref().map_or(0, M::state_len);
        let mut words = vec![0.0; n];
        if let Some(model) = &self.model {
            model.save_state(&mut words);
        }
        w.extend_from_slice(&(n as u32).to_le_bytes());
        for x in words {
            w.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        let total = (w.len() + 8) as u64;
        w[20..28].copy_from_slice(&total.to_le_bytes());
        let sum = fnv1a(&w);
        w.extend_from_slice(&sum.to_le_bytes());
        w
    }

    /// Parse a serialised state of this model.
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader { bytes, pos: 0 };
        if bytes.len() < 36 {
            return Err(format!(
                "{} bytes are too short to be a serialised FMU state",
                bytes.len()
            ));
        }
        if r.take(8)? != MAGIC {
            return Err("the bytes are not a serialised FMU state of this toolkit".into());
        }
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialised format version {version} is not the supported version {FORMAT_VERSION}"
            ));
        }
        if r.u64()? != layout_hash::<M, S>() {
            return Err(format!(
                "the state belongs to another model or another version of {}",
                M::INFO.model_identifier
            ));
        }
        let total = r.u64()?;
        if total != bytes.len() as u64 {
            return Err(format!(
                "the state says it is {total} bytes long but {} bytes were given",
                bytes.len()
            ));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body).to_le_bytes() != sum {
            return Err("checksum mismatch: the serialised state is corrupted".into());
        }
        let state = State::from_code(r.u8()?).ok_or("invalid state code")?;
        let initialized = r.flag()?;
        let terminated = r.flag()?;
        let status = Status::from_code(r.u8()?).ok_or("invalid status code")?;
        let has_stop = r.flag()?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let stop = r.f64()?;
        let last_successful_time = r.f64()?;
        let n = r.u32()? as usize;
        if n != M::VARIABLES.len() {
            return Err(format!(
                "the state holds {n} variables, the model has {}",
                M::VARIABLES.len()
            ));
        }
        let mut values = Values::start(M::VARIABLES);
        for (i, var) in M::VARIABLES.iter().enumerate() {
            let tag = r.u8()?;
            let bits = r.u64()?;
            let v = match (tag, var.kind) {
                (1, Kind::Real { .. }) => Value::Real(f64::from_bits(bits)),
                (2, Kind::Integer { .. }) => Value::Integer(bits as u32 as i32),
                (3, Kind::Boolean { .. }) => Value::Boolean(bits != 0),
                _ => {
                    return Err(format!(
                        "variable \"{}\" has the wrong type tag {tag} in the state",
                        var.name
                    ))
                }
            };
            values.slots_mut()[i] = v;
        }
        let nwords = r.u32()? as usize;
        let mut words = Vec::with_capacity(nwords.min(bytes.len() / 8));
        for _ in 0..nwords {
            words.push(r.f64()?);
        }
        if r.pos != bytes.len() - 8 {
            return Err("trailing bytes after the model state".into());
        }
        let model = if initialized {
            let mut model = M::prepare(&values)
                .map_err(|e| format!("the state holds an invalid parameter: {e}"))?;
            model.load_state(&words)?;
            Some(model)
        } else if nwords != 0 {
            return Err("an uninitialised state must not carry model words".into());
        } else {
            None
        };
        Ok(Snapshot {
            header: Header::new::<M, S>(Object::State),
            state,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            values,
            model,
            last: LastStep {
                status,
                last_successful_time,
                terminated,
            },
            surface: PhantomData,
        })
    }
}

/// The one-byte type tag of a slot in the serialised form.
fn tag(v: &Value) -> u8 {
    match v {
        Value::Real(_) => 1,
        Value::Integer(_) => 2,
        Value::Boolean(_) => 3,
    }
}

/// FNV-1a 64 over the surface's key, the identifier and the (name, type) of every variable: a
/// state from another model or FMI version, or from a build with another variable table, is
/// refused.
pub fn layout_hash<M: Model, S: Surface>() -> u64 {
    let mut bytes = Vec::new();
    bytes.extend_from_slice(M::INFO.model_identifier.as_bytes());
    for v in M::VARIABLES {
        bytes.push(0);
        bytes.extend_from_slice(v.name.as_bytes());
        bytes.push(match v.kind {
            Kind::Real { .. } => 1,
            Kind::Integer { .. } => 2,
            Kind::Boolean { .. } => 3,
        });
    }
    fnv1a_from(fnv1a(S::TAG_KEY.as_bytes()), &bytes)
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.bytes.len());
        let end = end.ok_or_else(|| format!("the state ends early at byte {}", self.pos))?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn flag(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("invalid flag byte {b} at {}", self.pos - 1)),
        }
    }
    fn u32(&mut self) -> Result<u32, String> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
}
