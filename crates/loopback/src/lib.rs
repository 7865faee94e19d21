//! 127.0.0.1 for programs that start local processes and hand them a port:
//! the multi-process tests, the soak and `teampeer bench`. A crate of its own,
//! below `testsupport`, so that binaries use the same port picker as the tests
//! without a test helper among their normal dependencies.
//!
//! Everything here is on 127.0.0.1: tests and tools talk to no other address.

use std::net::{Ipv4Addr, TcpListener};

/// A TCP port on 127.0.0.1 that was free a moment ago: the system's pick for a
/// listener bound to port 0, released again. Hand it to a process that listens
/// on it; another process may take it in between (rare: the system hands out
/// ports in turn), which the caller sees as a failed bind.
///
/// # Errors
/// No port can be bound on 127.0.0.1.
pub fn free_port() -> std::io::Result<u16> {
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0))?;
    Ok(listener.local_addr()?.port())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_port_is_on_loopback_and_free_again() {
        let port = free_port().expect("a port on 127.0.0.1");
        assert_ne!(port, 0);
        // Free again: a listener gets it (unless another process raced for it).
        let l = TcpListener::bind((Ipv4Addr::LOCALHOST, port)).expect("bind the free port");
        assert!(l.local_addr().expect("address").ip().is_loopback());
        assert_eq!(l.local_addr().expect("address").port(), port);
    }
}
