//! The per-model tag check: the header every instance and FMU state handed to an importer
//! starts with, and what it says about an object.
//!
//! A header is a `#[repr(C)]` [`Header`]: a magic number common to every FMU built on this
//! layer ([`HEADER_MAGIC`]), the layout version of the headers ([`HEADER_LAYOUT`]), what the
//! object is (instance or FMU state) and a tag per model and FMI version (FNV-1a of the
//! surface's key and the `modelIdentifier`, computed at compile time). So when an importer
//! passes the controller's instance to the plant's DoStep (both libraries loaded in one
//! process), or a state saved through one FMI version's functions to the other's, the
//! receiving function sees our magic and layout with another tag and refuses the object.
//!
//! This module decides from a header's fields; reading them through a raw pointer, before any
//! reference is formed, is the C surface's part.

#![forbid(unsafe_code)]

use std::marker::PhantomData;

use crate::surface::Surface;
use crate::Model;

/// The first eight bytes of every instance and FMU state of every FMU built on this layer.
pub const HEADER_MAGIC: u64 = u64::from_le_bytes(*b"fmi2rsHd");
/// The layout version of [`Header`] and of what follows it in an instance: a library with
/// another layout is treated as foreign (nothing of its headers beyond the magic is read).
/// Layout 2: an instance's header goes on with one function that logs through the instance.
pub const HEADER_LAYOUT: u32 = 2;

/// What a header heads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Object {
    Instance = 1,
    State = 2,
}

/// FNV-1a, 64 bit, continued from the hash `h` (start from [`FNV_OFFSET`]). A `const fn`, so
/// that each model's tag is derived from its identifier at compile time.
pub const fn fnv1a_from(mut h: u64, bytes: &[u8]) -> u64 {
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    h
}

/// The FNV-1a 64 offset basis: the hash of no bytes.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a, 64 bit.
pub const fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_from(FNV_OFFSET, bytes)
}

/// The tag of the model `M` exported through the surface `S`: a compile-time constant.
struct Tag<M, S>(PhantomData<(M, S)>);

impl<M: Model, S: Surface> Tag<M, S> {
    const VALUE: u64 = fnv1a_from(
        fnv1a(S::TAG_KEY.as_bytes()),
        M::INFO.model_identifier.as_bytes(),
    );
}

/// The tag of the model `M` in the headers of the surface `S`.
pub fn model_tag<M: Model, S: Surface>() -> u64 {
    Tag::<M, S>::VALUE
}

/// The common first field of every instance and FMU state.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    magic: u64,
    layout: u32,
    kind: u32,
    tag: u64,
}

/// What a header says about the object behind it, from the point of view of `M` through `S`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seen {
    /// The object asked for, of `M` through `S`.
    Ours,
    /// The kind asked for, of another model or made through another surface.
    OtherModel,
    /// Ours in magic and layout, but the other kind (an instance passed as a state).
    OtherKind,
    /// Magic or layout version not ours: nothing else of it may be read.
    Foreign,
}

impl Header {
    /// The header of an `object` of `M` made through `S`.
    pub fn new<M: Model, S: Surface>(object: Object) -> Header {
        Header {
            magic: HEADER_MAGIC,
            layout: HEADER_LAYOUT,
            kind: object as u32,
            tag: model_tag::<M, S>(),
        }
    }

    /// What this header says when an `expected` object of `M` through `S` is looked for.
    pub fn seen<M: Model, S: Surface>(&self, expected: Object) -> Seen {
        if self.magic != HEADER_MAGIC || self.layout != HEADER_LAYOUT {
            Seen::Foreign
        } else if self.kind != expected as u32 {
            let known = [Object::Instance, Object::State].map(|o| o as u32);
            if known.contains(&self.kind) {
                Seen::OtherKind
            } else {
                Seen::Foreign
            }
        } else if self.tag == model_tag::<M, S>() {
            Seen::Ours
        } else {
            Seen::OtherModel
        }
    }
}
