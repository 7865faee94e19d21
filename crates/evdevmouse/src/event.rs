//! The kernel's `struct input_event` on 64-bit Linux: 24 bytes, stable ABI
//! (`linux/input.h`): `struct timeval` (tv_sec, tv_usec as 64-bit longs), then
//! `__u16 type`, `__u16 code`, `__s32 value`, little-endian on x86-64 and arm64.

/// Bytes per event.
pub const EVENT_BYTES: usize = 24;

/// `EV_SYN`: a report boundary.
pub const EV_SYN: u16 = 0x00;
/// `EV_KEY`: a button (ignored).
pub const EV_KEY: u16 = 0x01;
/// `EV_REL`: relative motion.
pub const EV_REL: u16 = 0x02;
/// `SYN_REPORT`: the events since the last one form one report.
pub const SYN_REPORT: u16 = 0;
/// `SYN_DROPPED`: the kernel's buffer overran; events were lost.
pub const SYN_DROPPED: u16 = 3;
/// `REL_X`: counts to the mouse's right.
pub const REL_X: u16 = 0x00;
/// `REL_Y`: counts towards the mouse's back (screen down).
pub const REL_Y: u16 = 0x01;

/// One input event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputEvent {
    /// Kernel time of the event, µs since its clock's epoch.
    pub time_us: i64,
    /// Event type (`EV_*`).
    pub kind: u16,
    /// Event code (`REL_*`, `SYN_*`, …).
    pub code: u16,
    /// Value (counts for `EV_REL`).
    pub value: i32,
}

impl InputEvent {
    /// Decodes one event from its 24 bytes.
    #[must_use]
    pub fn from_bytes(b: &[u8; EVENT_BYTES]) -> Self {
        let i64_at = |i: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&b[i..i + 8]);
            i64::from_le_bytes(w)
        };
        let sec = i64_at(0);
        let usec = i64_at(8);
        Self {
            time_us: sec.saturating_mul(1_000_000).saturating_add(usec),
            kind: u16::from_le_bytes([b[16], b[17]]),
            code: u16::from_le_bytes([b[18], b[19]]),
            value: i32::from_le_bytes([b[20], b[21], b[22], b[23]]),
        }
    }

    /// The event's 24 bytes (for writing a recording).
    #[must_use]
    pub fn to_bytes(&self) -> [u8; EVENT_BYTES] {
        let mut b = [0u8; EVENT_BYTES];
        b[0..8].copy_from_slice(&self.time_us.div_euclid(1_000_000).to_le_bytes());
        b[8..16].copy_from_slice(&self.time_us.rem_euclid(1_000_000).to_le_bytes());
        b[16..18].copy_from_slice(&self.kind.to_le_bytes());
        b[18..20].copy_from_slice(&self.code.to_le_bytes());
        b[20..24].copy_from_slice(&self.value.to_le_bytes());
        b
    }
}

/// Every whole event in `bytes`; a cut-short last event is left out (a
/// recording that ended mid-write).
pub fn decode_all(bytes: &[u8]) -> impl Iterator<Item = InputEvent> + '_ {
    bytes.chunks_exact(EVENT_BYTES).filter_map(|c| {
        <&[u8; EVENT_BYTES]>::try_from(c)
            .ok()
            .map(InputEvent::from_bytes)
    })
}
