//! The [`Logger`](crate::Logger)'s calls per message kind, a file each; they share the
//! buffered stream ([`crate::writer`]), the paths ([`crate::paths`]), the styles
//! ([`crate::style`]) and the tables ([`crate::tables`]), which depend on none of them.

mod bias;
mod latency;
mod points;
mod reference;
mod sensors;
mod status;
mod truth;
