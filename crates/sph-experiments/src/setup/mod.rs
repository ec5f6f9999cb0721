//! What to run: the paper's runs and figure times ([`paper`]), the named setups ([`variant`]),
//! and the one resolver from overrides to a validated configuration ([`resolve`]), with the one
//! description of a configuration in words ([`describe`]) and the physics paths it runs through
//! ([`paths`]).

pub mod describe;
pub mod paper;
pub mod paths;
pub mod resolve;
pub mod variant;

pub use describe::describe;
pub use paper::{Run, Which};
pub use resolve::{resolve, resolve_strict, Override, Resolved, SetupError};
pub use variant::Variant;
