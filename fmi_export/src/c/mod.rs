//! The C mechanics every C surface shares, whatever its FMI version: the boxed instance and
//! its header, the check of instance and FMU-state pointers, the guarded access to an
//! instance inside the panic boundary, FreeInstance, C arrays and strings as slices, the text
//! exports the packager reads, and the FMU-state functions. Everything here is generic over
//! the [`crate::Surface`] (for the names in messages and the tag) and, where FMI 2.0 and FMI
//! 3.0 differ only in a C type, over that type: [`crate::fmi2`] and [`crate::fmi3`] call
//! these bodies from their forwarders.
//!
//! # What cannot be checked
//!
//! The header check needs a pointer to readable memory. A pointer to freed memory (an
//! instance after FreeInstance, a state after FreeFMUState) or to anything that is not an
//! object of ours cannot be recognised: passing one is the caller's error, and what then
//! happens is undefined. Both standards make the same demand of the importer.
//!
//! In the `# Safety` sections of every C surface, "`c` a live instance" means what
//! [`raw::instance_ptr`] asks: NULL, a live instance of any FMU built on this layer (through
//! either FMI version), or other readable memory of at least the size of a header; a state
//! likewise (as [`state::state_at`]).
//!
//! Every file holds `unsafe` code ([`forward`] the one call of each exported forwarder);
//! every `unsafe` block says why it is sound in a `// SAFETY:` comment.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

pub mod forward;
pub mod raw;
pub mod state;
