//! # How the plugin API may evolve
//!
//! The plugin API has its own version (`plugin-api/Cargo.toml`), independent of eventlab's.
//! abi_stable checks it when a library is loaded: the same major version is required, and a
//! plugin built against a *newer* minor than the host's is refused (the host cannot know
//! the fields it added).
//!
//! ## Allowed in a minor version (1.x → 1.x+1)
//! - New fields at the **end** of [`BaselineMod`](crate::ffi::BaselineMod) or
//!   [`DatasetMod`](crate::ffi::DatasetMod), after the field marked
//!   `#[sabi(last_prefix_field)]`. The host reads them through the `Option`-returning
//!   accessors abi_stable generates, and says "plugin too old for X" when they are absent.
//!   This is the preferred way to add a capability (for example an in-process
//!   `run_batch` entry point).
//! - New [`ErrorCode`](crate::ErrorCode) constants (it is a transparent integer).
//! - New optional fields in the JSON types of [`types`](crate::types), with
//!   `#[serde(default)]`; new variants of JSON enums only when older hosts never receive
//!   them unasked.
//!
//! - JSON structs that plugins build are `#[non_exhaustive]` with a constructor and
//!   `with_*` methods ([`MatrixOutput::new`](crate::types::MatrixOutput::new)), so a new
//!   field is not a source break for plugin authors either.
//!
//! ## Forbidden without a major version
//! - Removing, reordering or retyping a root-module field or a `PluginInfo`/`PluginError`
//!   field; moving `last_prefix_field`.
//! - Adding, removing or changing methods of the `#[sabi_trait]` traits
//!   ([`FfiBaseline`](crate::ffi::FfiBaseline), [`FfiDataset`](crate::ffi::FfiDataset)).
//!   abi_stable's docs allow appending trait methods, but in practice (abi_stable issue #118,
//!   BUILD_NOTES gotcha 2) it refused such libraries; eventlab therefore treats the trait
//!   vtables as frozen per major version.
//! - Adding a [`PluginKind`](crate::PluginKind) variant (the enum is exhaustive).
//! - Renaming or removing a JSON field, or making an optional one required.
//!
//! ## What a major bump costs
//! Every plugin is rebuilt (`eventlab plugins build`); community plugins pinned to an old
//! revision must be updated. The host names both versions and the fix when it refuses one.
//!
//! ## History
//! - **1.1.0**: [`MatrixOutput::places`](crate::types::MatrixOutput::places), a method's
//!   own places ([`MethodPlaces`](crate::types::MethodPlaces)) for ground truth; the
//!   `MatrixOutput` constructor and `#[non_exhaustive]`. Hosts at 1.0 refuse 1.1 plugins,
//!   so they never misread such a matrix's ids as frame indices.
//! - **1.0.0**: the first stable API.
