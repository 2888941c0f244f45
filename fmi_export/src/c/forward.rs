//! [`__c_forward!`](crate::__c_forward): the one shape of every exported function of both C
//! surfaces, a `#[no_mangle] unsafe extern "C"` forwarder whose body is one call of a generic
//! body with the C arguments as they are. Written once so that the `unsafe` call, its
//! `// SAFETY:` comment and the attributes cannot differ between FMI 2.0 and FMI 3.0.

/// One `#[no_mangle] unsafe extern "C"` function per line `fn name(args) -> ret = body;` (with
/// `[extra, ...]` after the body: arguments passed before the C arguments), whose body calls
/// `body` with the C arguments as they are. Used by [`export_fmi2!`](crate::export_fmi2) and
/// [`export_fmi3!`](crate::export_fmi3).
#[doc(hidden)]
#[macro_export]
macro_rules! __c_forward {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?
        = $body:path $([$($extra:expr),+])?;)+) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
            // SAFETY: the caller (the importer; the packager for the text exports) upholds the
            // contract of the function forwarded to: the calling contract of the FMI version
            // whose function this is.
            unsafe { $body($($($extra,)+)? $($arg),*) }
        }
    )+};
}
