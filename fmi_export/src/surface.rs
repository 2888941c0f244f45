//! What a C surface tells the core: the contract between the version-free instance logic and
//! one FMI version's C functions.
//!
//! The core's messages name the entry point that was called and, where they say how to
//! recover, other entry points ("fmi2Reset or fmi2SetFMUstate recover"). Those names, the
//! standard's name, the shape of the importer's logger and the key that keeps one version's
//! instances and FMU states apart from another's are all a surface knows and the core does
//! not; so are the words of its types, whether it declares an independent variable, and how it
//! derives its token from its model description. A surface is a type (FMI 2.0's is
//! [`crate::fmi2::Fmi2`], FMI 3.0's [`crate::fmi3::Fmi3`]) that implements [`Surface`];
//! [`crate::Instance`], [`crate::snapshot::Snapshot`] and the tag of [`crate::header`] are
//! generic over it, so that one model can be exported through two surfaces at once without
//! either copying the logic.

#![forbid(unsafe_code)]

use crate::logger::LogCallback;
use crate::variable::{Kind, SlotType};
use crate::{DescribeError, Model, Status};

/// The names a surface gives the entry points and arguments the core's messages mention.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Names {
    /// The standard, as in "FMI 2.0 requires a non-empty name".
    pub standard: &'static str,
    /// The instantiation argument that identifies the model description (`fmuGUID`).
    pub token: &'static str,
    /// What that argument is called in a sentence (`GUID`).
    pub token_kind: &'static str,
    /// An FMU state, as messages call it (`FMUstate`).
    pub fmu_state: &'static str,
    /// An instance pointer, as messages call it (`fmi2Component`).
    pub component: &'static str,
    pub free_instance: &'static str,
    pub set_debug_logging: &'static str,
    /// The entry point that takes start time, stop time and tolerance.
    pub setup_experiment: &'static str,
    pub enter_initialization_mode: &'static str,
    pub exit_initialization_mode: &'static str,
    pub terminate: &'static str,
    pub reset: &'static str,
    pub do_step: &'static str,
    pub get_fmu_state: &'static str,
    pub set_fmu_state: &'static str,
    pub free_fmu_state: &'static str,
    pub serialized_fmu_state_size: &'static str,
    pub serialize_fmu_state: &'static str,
    pub deserialize_fmu_state: &'static str,
}

/// One FMI version's C surface, as the core sees it.
pub trait Surface: Sized + 'static {
    /// The names of the entry points in messages.
    const NAMES: Names;
    /// Keys this surface's instances and FMU states, in-memory and serialised: it goes into
    /// the per-model tag ([`crate::header::model_tag`]) and the serialised layout hash, so a
    /// state saved through one surface is refused by another. FMI 2.0's key is empty, which
    /// leaves its tags and serialised states as they were before there was a second surface.
    const TAG_KEY: &'static str;
    /// Whether this surface's model description declares the independent variable `time`
    /// ([`crate::variable::TIME`]), at the value reference after the table's last
    /// ([`crate::variable::time_value_reference`]): FMI 3.0 requires one, FMI 2.0 has none. The
    /// instance answers a get of it with its current time and refuses a set.
    const DECLARES_TIME: bool;
    /// The importer's logger, as copied at instantiation.
    type Callback: LogCallback;

    /// The standard's name of a status (`fmi2Warning`), for the log categories' descriptions.
    fn status_name(status: Status) -> &'static str;

    /// The standard's name of a variable's type (`Real` in FMI 2.0, `Float64` in FMI 3.0), for
    /// messages.
    fn type_name(kind: &Kind) -> &'static str;

    /// The token of `M`'s model description (FMI 2.0's GUID), derived from the description
    /// this surface writes; [`crate::describe::ModelToken`] keeps it once derived.
    fn derive_token<M: Model>() -> Result<String, DescribeError>;
}

/// Whether two strings are equal, at compile time: the export macros check with it that every
/// generated get or set function's symbol is the name its value type logs.
pub const fn same_name(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// One value type of a surface as its get and set functions see it (FMI 2.0's `fmi2Real`,
/// FMI 3.0's `fmi3Float64`): the C element, the slot it reads and writes, the names of its two
/// functions and the conversions, the only thing that differs between the functions of two
/// types. Each surface's export macro generates the functions of a type from one line naming
/// it.
pub trait ValueType {
    /// The element of the C value array.
    type C: Copy;
    /// The slot the value lives in.
    type Slot: SlotType;
    /// The name of the get function, as exported and as logged.
    const GET: &'static str;
    /// The name of the set function, as exported and as logged.
    const SET: &'static str;
    /// A slot's value as the C element.
    fn to_c(x: Self::Slot) -> Self::C;
    /// A C element as a slot's value.
    fn from_c(x: Self::C) -> Self::Slot;
}
