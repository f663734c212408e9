//! The export macros: one line per plugin crate.

/// Exports a [`Baseline`](crate::Baseline) implementation as this library's root module.
///
/// ```ignore
/// eventlab_plugin_api::export_baseline!(MyMethod);
/// ```
/// This defines `pub fn eventlab_root_module() -> BaselineMod_Ref`, which in-process tests
/// call directly and the host reaches through the library header.
#[macro_export]
macro_rules! export_baseline {
    ($ty:ty) => {
        // A module so that the items abi_stable generates beside the function (an
        // undocumented static) do not trip `#![deny(missing_docs)]` in plugin crates.
        #[allow(missing_docs)]
        #[doc(hidden)]
        mod __eventlab_root_module {
            #[allow(unused_imports)]
            use super::*;
            /// This library's root module (exported for the eventlab host).
            #[$crate::__private::abi_stable::export_root_module]
            pub fn eventlab_root_module() -> $crate::ffi::BaselineMod_Ref {
                $crate::__private::baseline_module::<$ty>()
            }
        }
        pub use __eventlab_root_module::eventlab_root_module;
    };
}

/// Exports a [`Dataset`](crate::Dataset) implementation as this library's root module.
#[macro_export]
macro_rules! export_dataset {
    ($ty:ty) => {
        // A module so that the items abi_stable generates beside the function (an
        // undocumented static) do not trip `#![deny(missing_docs)]` in plugin crates.
        #[allow(missing_docs)]
        #[doc(hidden)]
        mod __eventlab_root_module {
            #[allow(unused_imports)]
            use super::*;
            /// This library's root module (exported for the eventlab host).
            #[$crate::__private::abi_stable::export_root_module]
            pub fn eventlab_root_module() -> $crate::ffi::DatasetMod_Ref {
                $crate::__private::dataset_module::<$ty>()
            }
        }
        pub use __eventlab_root_module::eventlab_root_module;
    };
}
