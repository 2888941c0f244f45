//! [`modes!`]: the value type of a `mode(T)` parameter declared once, as a table of its variants
//! with their codes, names and labels.
//!
//! Why here: the maths crates' mode parameters (the controller's `q_mode`, the plant's `model`)
//! are stored as Integers through this crate's tables, and each mode is also named (in the SSP
//! archive's configurations, in Python) and labelled (in the paper's report). One macro writes
//! the enum, its list, its three spellings and the conversions both ways, so that every mode
//! type is built the same way and no consumer spells a mode again.
//!
//! The parse from a name needs an allocator (its error holds the name), so it comes with this
//! crate's `std` feature, through the helper [`__mode_names!`](crate::__mode_names), which
//! is empty without it; the rest is `core`. Every path the expansion names starts at `::core`
//! or `$crate`, so a `no_std` crate can invoke the macro whatever this crate's features are.

/// Declares a fieldless `#[repr(i32)]` enum whose variants each have a code (the Integer the
/// parameter stores), a name (its `Display` and `FromStr` form) and a label (its name in prose),
/// with `ALL` (every variant, in declaration order), `code()`, `name()` and `label()`, the
/// conversions `TryFrom<i32>` and `From<Self> for i32`, and the two errors of a conversion that
/// fails: an unknown code and an unknown name, each with its message (`{0}` is the code or the
/// name). The parse from a name and its error exist with this crate's `std` feature only.
///
/// ```
/// param_table::modes! {
///     /// A switch.
///     #[derive(Default)]
///     pub enum Switch {
///         /// Off.
///         #[default]
///         Off = 0, "off", "switched off";
///         /// On.
///         On = 1, "on", "switched on";
///     }
///     /// An integer that is not a switch.
///     pub struct SwitchError(i32) = "switch {0} is neither 0 nor 1";
///     /// A name that is not a switch's.
///     pub struct SwitchNameError(String) = "\"{0}\" is neither off nor on";
/// }
/// assert_eq!(Switch::ALL, [Switch::Off, Switch::On]);
/// assert_eq!(Switch::try_from(1), Ok(Switch::On));
/// # #[cfg(feature = "std")] // the parse from a name needs `std`
/// assert_eq!("off".parse::<Switch>(), Ok(Switch::Off));
/// assert_eq!(Switch::On.to_string(), "on");
/// assert_eq!(Switch::On.label(), "switched on");
/// assert_eq!(SwitchError(2).to_string(), "switch 2 is neither 0 nor 1");
/// ```
#[macro_export]
macro_rules! modes {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $(
                $(#[$vmeta:meta])*
                $variant:ident = $code:literal, $text:literal, $label:literal;
            )+
        }
        $(#[$code_meta:meta])*
        $code_vis:vis struct $code_error:ident(i32) = $code_message:literal;
        $(#[$name_meta:meta])*
        $name_vis:vis struct $name_error:ident(String) = $name_message:literal;
    ) => {
        $(#[$meta])*
        #[repr(i32)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        $vis enum $name {
            $(
                $(#[$vmeta])*
                $variant = $code,
            )+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: [$name; [$($name::$variant),+].len()] = [$($name::$variant),+];

            /// The Integer the parameter stores.
            pub const fn code(self) -> i32 {
                self as i32
            }

            /// The name: the `Display` and `FromStr` form.
            pub const fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }

            /// The name in prose.
            pub const fn label(self) -> &'static str {
                match self {
                    $($name::$variant => $label,)+
                }
            }
        }

        $(#[$code_meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        $code_vis struct $code_error(pub i32);

        impl ::core::fmt::Display for $code_error {
            fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                ::core::write!(f, $code_message, self.0)
            }
        }

        impl ::core::error::Error for $code_error {}

        $crate::__mode_names! {
            $name;
            $(#[$name_meta])*
            $name_vis struct $name_error = $name_message;
        }

        impl ::core::convert::TryFrom<i32> for $name {
            type Error = $code_error;

            fn try_from(code: i32) -> ::core::result::Result<Self, $code_error> {
                $name::ALL
                    .into_iter()
                    .find(|m| m.code() == code)
                    .ok_or($code_error(code))
            }
        }

        impl ::core::convert::From<$name> for i32 {
            fn from(mode: $name) -> i32 {
                mode.code()
            }
        }

        impl ::core::fmt::Display for $name {
            fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

/// The part of [`modes!`] that needs an allocator: the error of an unknown name, which holds
/// the name, and the parse from a name. With this crate's `std` feature.
#[cfg(feature = "std")]
#[doc(hidden)]
#[macro_export]
macro_rules! __mode_names {
    (
        $name:ident;
        $(#[$name_meta:meta])*
        $name_vis:vis struct $name_error:ident = $name_message:literal;
    ) => {
        $(#[$name_meta])*
        #[derive(Debug, Clone, PartialEq, Eq)]
        $name_vis struct $name_error(pub $crate::__std::String);

        impl ::core::fmt::Display for $name_error {
            fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                ::core::write!(f, $name_message, self.0)
            }
        }

        impl ::core::error::Error for $name_error {}

        impl ::core::str::FromStr for $name {
            type Err = $name_error;

            fn from_str(s: &str) -> ::core::result::Result<Self, $name_error> {
                $name::ALL
                    .into_iter()
                    .find(|m| m.name() == s)
                    .ok_or_else(|| $name_error($crate::__std::ToString::to_string(s)))
            }
        }
    };
}

/// Without `std` a mode has no parse from its name (see the `std` version).
#[cfg(not(feature = "std"))]
#[doc(hidden)]
#[macro_export]
macro_rules! __mode_names {
    ($($ignored:tt)*) => {};
}
