//! No code: the workspace's rules live in this crate's tests.
//!
//! - `tests/layering.rs`: each crate in the root `Cargo.toml`'s internal list
//!   depends (normal, build or dev) only on crates listed before it; apps
//!   depend on any listed crate and on no app.
//! - `tests/config_docs.rs`: every configuration field's doc comment states
//!   its default (`Default: …`, or `Required`), and the stated value is the
//!   real one.
