//! Input files: reading YAML with every value's place, typed specs, and errors that name the
//! file, the line, the key and the fix.
//!
//! - [`node`]: the YAML text as a tree of [`Node`]s with [`Mark`]s (line, column).
//! - [`de`]: serde reading of a node tree into `#[serde(deny_unknown_fields)]` structs.
//! - [`validate`]: value checks ([`Validate`], [`Check`]) after reading.
//! - [`document`]: a loaded file, [`Document::read`] = read + validate + place the issues.
//! - [`error`]: [`LoadError`], [`Issue`], [`FieldPath`], [`did_you_mean`].
//! - [`schedule`]: the voltage schedule CSV of `utilitor drive`.

pub mod de;
pub mod document;
pub mod error;
pub mod node;
pub mod schedule;
pub mod validate;

pub use document::Document;
pub use error::{did_you_mean, FieldPath, Issue, LoadError, PathSegment};
pub use node::{Mark, Node, Value};
pub use schedule::Schedule;
pub use validate::{Check, Validate};
