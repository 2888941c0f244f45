//! What an operation of the core reports: the status codes FMI 2.0 and FMI 3.0 share.
//!
//! Both standards know OK, Warning, Discard, Error and Fatal, with the same meaning and the
//! same C values (0 to 4); FMI 2.0 adds `fmi2Pending` for asynchronous steps, which this layer
//! never enters. A C surface turns a [`Status`] into its own `fmi2Status` or `fmi3Status`
//! (a conversion the compiler reduces to nothing, the values being equal).

#![forbid(unsafe_code)]

/// The outcome of an operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

impl Status {
    /// The one-byte code of the FMU-state serialisation (the C value).
    pub(crate) fn code(self) -> u8 {
        self as u8
    }

    /// The status of a code written by [`Status::code`].
    pub(crate) fn from_code(code: u8) -> Option<Status> {
        [
            Status::Ok,
            Status::Warning,
            Status::Discard,
            Status::Error,
            Status::Fatal,
        ]
        .get(usize::from(code))
        .copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_are_the_c_values() {
        for code in 0..5 {
            let s = Status::from_code(code).unwrap();
            assert_eq!((s.code(), s as u8), (code, code));
        }
        assert_eq!(Status::from_code(5), None);
    }
}
