//! The door the live server is reached through. The `foxglove` crate's server accepts only the
//! subprotocol names `foxglove.sdk.v1` and `foxglove.sdk.v1.1`, but older Foxglove apps and
//! Lichtblick offer the protocol's first name, `foxglove.websocket.v1`, which Foxglove
//! describes as the same protocol. This front listens on the port the user asked for, passes
//! each connection through to the server on a private port, and renames the subprotocol in
//! the two handshake headers when a client offers only the first name. Everything after the
//! handshake passes through untouched.

use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::{self, JoinHandle};
use std::time::Duration;

/// The protocol's first name, as older Foxglove apps and Lichtblick offer it.
pub(crate) const LEGACY_SUBPROTOCOL: &str = "foxglove.websocket.v1";
/// The same protocol's name today, which the server accepts.
const SUBPROTOCOL: &str = "foxglove.sdk.v1";
/// A handshake's headers are well under this; a client sending more is not a WebSocket client.
const MAX_HEADER_BYTES: usize = 16 * 1024;
/// A client that has not finished its handshake by then is dropped.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(10);
/// Connections served at once; more are closed at once, so a flood cannot exhaust threads.
const MAX_CONNECTIONS: usize = 128;

/// A listening front. Dropping it stops accepting; connections end when the server stops.
pub(crate) struct Front {
    address: SocketAddr,
    stopping: Arc<AtomicBool>,
    acceptor: Option<JoinHandle<()>>,
}

impl Front {
    /// Listens on 127.0.0.1:`port` (0: any free port) and passes connections to `server`.
    pub(crate) fn start(port: u16, server: SocketAddr) -> io::Result<Front> {
        let listener = TcpListener::bind(("127.0.0.1", port))?;
        let address = listener.local_addr()?;
        let stopping = Arc::new(AtomicBool::new(false));
        let open = Arc::new(AtomicUsize::new(0));
        let stop = Arc::clone(&stopping);
        let acceptor = thread::Builder::new()
            .name("carsim-live-front".into())
            .spawn(move || {
                for client in listener.incoming() {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let Ok(client) = client else { continue };
                    if open.load(Ordering::Relaxed) >= MAX_CONNECTIONS {
                        continue; // dropped: closed
                    }
                    open.fetch_add(1, Ordering::Relaxed);
                    let open = Arc::clone(&open);
                    let spawned = thread::Builder::new()
                        .name("carsim-live-connection".into())
                        .spawn(move || {
                            // A connection that fails only ends itself.
                            let _ = pass_through(client, server);
                            open.fetch_sub(1, Ordering::Relaxed);
                        });
                    if spawned.is_err() {
                        // No thread for it: the connection was dropped with the closure.
                        continue;
                    }
                }
            })?;
        Ok(Front {
            address,
            stopping,
            acceptor: Some(acceptor),
        })
    }

    /// The port it listens on (the one picked, where 0 was asked for).
    pub(crate) fn port(&self) -> u16 {
        self.address.port()
    }
}

impl Drop for Front {
    fn drop(&mut self) {
        self.stopping.store(true, Ordering::Relaxed);
        // Wake the acceptor, blocked in accept, so it sees the flag.
        let _ = TcpStream::connect_timeout(&self.address, Duration::from_secs(1));
        if let Some(acceptor) = self.acceptor.take() {
            let _ = acceptor.join();
        }
    }
}

/// One connection: the handshake with the subprotocol renamed if need be, then both
/// directions copied until either side closes.
fn pass_through(mut client: TcpStream, server: SocketAddr) -> io::Result<()> {
    client.set_read_timeout(Some(HANDSHAKE_TIMEOUT))?;
    let (request, early) = read_head(&mut client)?;
    let (request, renamed) = rename_offer(&request);
    let mut upstream = TcpStream::connect_timeout(&server, HANDSHAKE_TIMEOUT)?;
    upstream.set_read_timeout(Some(HANDSHAKE_TIMEOUT))?;
    upstream.write_all(request.as_bytes())?;
    upstream.write_all(&early)?;
    let (response, early) = read_head(&mut upstream)?;
    let response = if renamed {
        rename_answer(&response)
    } else {
        response
    };
    client.write_all(response.as_bytes())?;
    client.write_all(&early)?;
    client.set_read_timeout(None)?;
    upstream.set_read_timeout(None)?;
    client.set_nodelay(true)?;
    upstream.set_nodelay(true)?;

    let (mut from_client, mut to_server) = (client.try_clone()?, upstream.try_clone()?);
    let uplink = thread::Builder::new()
        .name("carsim-live-uplink".into())
        .spawn(move || {
            let _ = io::copy(&mut from_client, &mut to_server);
            let _ = to_server.shutdown(Shutdown::Write);
        })?;
    let _ = io::copy(&mut upstream, &mut client);
    // The server closed (or the client went): end both directions.
    let _ = client.shutdown(Shutdown::Both);
    let _ = upstream.shutdown(Shutdown::Both);
    let _ = uplink.join();
    Ok(())
}

/// Reads an HTTP head (up to its blank line) and returns it with any bytes read past it.
fn read_head(stream: &mut TcpStream) -> io::Result<(String, Vec<u8>)> {
    let mut bytes = Vec::with_capacity(1024);
    let mut chunk = [0u8; 2048];
    loop {
        if let Some(end) = bytes.windows(4).position(|w| w == b"\r\n\r\n") {
            let rest = bytes.split_off(end + 4);
            let head = String::from_utf8(bytes)
                .map_err(|_| io::Error::new(io::ErrorKind::InvalidData, "a head not in UTF-8"))?;
            return Ok((head, rest));
        }
        if bytes.len() > MAX_HEADER_BYTES {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "a head too long",
            ));
        }
        let read = stream.read(&mut chunk)?;
        if read == 0 {
            return Err(io::ErrorKind::UnexpectedEof.into());
        }
        bytes.extend_from_slice(&chunk[..read]);
    }
}

/// Whether a header line is `Sec-WebSocket-Protocol`, and if so its value.
fn protocol_header(line: &str) -> Option<&str> {
    let (name, value) = line.split_once(':')?;
    name.trim()
        .eq_ignore_ascii_case("sec-websocket-protocol")
        .then_some(value)
}

/// The request with `foxglove.websocket.v1` offered as `foxglove.sdk.v1`, when the client
/// offers the first name and none of the server's; and whether it was renamed.
pub(crate) fn rename_offer(request: &str) -> (String, bool) {
    let offered: Vec<&str> = request
        .split("\r\n")
        .filter_map(protocol_header)
        .flat_map(|value| value.split(','))
        .map(str::trim)
        .collect();
    let knows_server = offered.iter().any(|p| p.starts_with("foxglove.sdk."));
    if knows_server || !offered.contains(&LEGACY_SUBPROTOCOL) {
        return (request.to_owned(), false);
    }
    (
        replace_in_protocol_headers(request, LEGACY_SUBPROTOCOL, SUBPROTOCOL),
        true,
    )
}

/// The server's answer with the subprotocol named as the client offered it.
pub(crate) fn rename_answer(response: &str) -> String {
    replace_in_protocol_headers(response, SUBPROTOCOL, LEGACY_SUBPROTOCOL)
}

fn replace_in_protocol_headers(head: &str, from: &str, to: &str) -> String {
    head.split("\r\n")
        .map(|line| match protocol_header(line) {
            Some(value) => {
                let name = &line[..line.len() - value.len() - 1];
                let values: Vec<&str> = value
                    .split(',')
                    .map(|p| if p.trim() == from { to } else { p.trim() })
                    .collect();
                format!("{name}: {}", values.join(", "))
            }
            None => line.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\r\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    const OLD: &str =
        "GET / HTTP/1.1\r\nHost: x\r\nsec-websocket-protocol: foxglove.websocket.v1\r\n\r\n";

    #[test]
    fn only_an_offer_of_the_first_name_alone_is_renamed() {
        let (renamed, changed) = rename_offer(OLD);
        assert!(changed);
        assert_eq!(
            renamed,
            "GET / HTTP/1.1\r\nHost: x\r\nsec-websocket-protocol: foxglove.sdk.v1\r\n\r\n"
        );
        let both = "GET / HTTP/1.1\r\nSec-WebSocket-Protocol: foxglove.websocket.v1, foxglove.sdk.v1\r\n\r\n";
        assert_eq!(rename_offer(both), (both.to_owned(), false));
        let other = "GET / HTTP/1.1\r\nSec-WebSocket-Protocol: chat\r\n\r\n";
        assert_eq!(rename_offer(other), (other.to_owned(), false));
        let none = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
        assert_eq!(rename_offer(none), (none.to_owned(), false));
    }

    #[test]
    fn the_answer_names_the_subprotocol_as_offered() {
        let answer = "HTTP/1.1 101 Switching Protocols\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\nUpgrade: websocket\r\n\r\n";
        assert_eq!(
            rename_answer(answer),
            "HTTP/1.1 101 Switching Protocols\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\nUpgrade: websocket\r\n\r\n"
        );
    }
}
