//! The game interface in the browser (the report's outside-computer game
//! interface, fed there by the Relay agent).
//!
//! - [`source`]: where frames come from — a recording read whole, or live
//!   telemetry datagrams from one or more robots;
//! - [`camera`]: the camera page's data: omni frames, their colour classes and
//!   the features the vision finds, through each calibration given;
//! - [`server`]: the connections, on plain threads and within [`server::Limits`];
//! - [`http`]: one request head read, its Host and Origin checked, one response;
//! - [`websocket`]: the page's websocket, recorded or live, with pings;
//! - the page itself (`src/page/`: HTML, SVG, JS, no build step) is embedded
//!   with `include_str!`.
//!
//! Use on a real field and the wire protocol: `docs/viewer.md`.

pub mod camera;
pub mod http;
pub mod server;
pub mod source;
pub mod websocket;
