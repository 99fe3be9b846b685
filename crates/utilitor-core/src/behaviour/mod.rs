//! The Behaviour Synthesis Architecture (BSA): behaviour patterns map stimuli to utilitors,
//! utilitors are synthesised per degree of freedom, packets switch patterns on sensory
//! conditions, scripts sequence packets, drives are internal state.
//!
//! - [`curve`]: f_r and f_u ([`Curve`]); [`synthesis`]: eqs. (10)–(12) ([`synthesize`], [`Utilitor`]).
//! - [`condition`]: the condition language of packets and scripts ([`Expr`]).

pub mod condition;
pub mod curve;
pub mod synthesis;

pub use condition::{ConditionError, Expr};
pub use curve::Curve;
pub use synthesis::{synthesize, Resultant, Utilitor};
