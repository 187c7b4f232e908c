//! Is a Rerun viewer really listening? A TCP connection only says that some program accepted
//! it (a silent listener, a web server, another tool on port 9876 all do). Before a run is
//! streamed, this module speaks the first words of the viewer's own protocol: the HTTP/2
//! connection preface (the viewer's gRPC server must answer with its SETTINGS frame) and one
//! gRPC call of the viewer's message-proxy service, `ReadMessages`, whose answer must be an
//! open stream with status 200, not an error. Every step has a time limit, so a program that
//! accepts and then never answers is reported within [`HANDSHAKE_TIMEOUT`].
//!
//! The frames are written by hand (RFC 9113 §3.4, §4.1, §6; RFC 7541 for the header block,
//! literal fields only) because the check needs one request and a look at the first bytes of
//! the answer; a full HTTP/2 client (tonic, as Rerun itself uses) would need an async runtime
//! here, and would not give a time limit on its own handshake.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

/// The most a viewer may take to accept, answer the preface and answer the call.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(3);

/// The gRPC method called: the viewer's stream of messages (answered at once with the
/// stream's headers; nothing is sent to the viewer).
const METHOD: &str = "/rerun.sdk_comms.v1alpha1.MessageProxyService/ReadMessages";

/// Checks that a Rerun viewer (a gRPC server of the message-proxy service) answers at `addr`.
/// The error says what happened instead, in words.
pub fn check_viewer(addr: &SocketAddr) -> Result<(), String> {
    let deadline = Instant::now() + HANDSHAKE_TIMEOUT;
    let mut s = TcpStream::connect_timeout(addr, HANDSHAKE_TIMEOUT)
        .map_err(|e| hydropos_core::outputs::io_reason(&e))?;
    let _ = s.set_nodelay(true);
    s.set_write_timeout(Some(HANDSHAKE_TIMEOUT))
        .map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    out.extend_from_slice(b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n");
    frame(&mut out, 0x4, 0, 0, &[]); // SETTINGS, defaults
    frame(&mut out, 0x1, 0x4, 1, &request_headers(addr)); // HEADERS, END_HEADERS
    frame(&mut out, 0x0, 0x1, 1, &[0, 0, 0, 0, 0]); // DATA: an empty message, END_STREAM
    s.write_all(&out).map_err(|e| e.to_string())?;
    let silent = || {
        format!(
            "a program accepted the connection but did not answer as a Rerun viewer within {} s",
            HANDSHAKE_TIMEOUT.as_secs()
        )
    };
    let mut settings = false;
    loop {
        let Some((kind, flags, stream, payload)) = read_frame(&mut s, deadline)? else {
            return Err(silent());
        };
        if !settings {
            if kind != 0x4 {
                return Err(
                    "a program answered, but not as a Rerun viewer (it does not speak HTTP/2)"
                        .into(),
                );
            }
            settings = true;
        }
        match kind {
            0x4 if flags & 0x1 == 0 => {
                let mut ack = Vec::new();
                frame(&mut ack, 0x4, 0x1, 0, &[]);
                s.write_all(&ack).map_err(|e| e.to_string())?;
            }
            0x1 if stream == 1 => {
                let block = header_block(flags, &payload);
                // `:status: 200` is entry 8 of HPACK's static table, sent as the single byte
                // 0x88; a gRPC error (no such service) is a headers-only answer that ends the
                // stream at once.
                if block.first() != Some(&0x88) {
                    return Err(
                        "a program answered, but not as a Rerun viewer (the call was refused)"
                            .into(),
                    );
                }
                if flags & 0x1 != 0 {
                    return Err(
                        "a gRPC server answered, but it is not a Rerun viewer (it has no \
                                message proxy)"
                            .into(),
                    );
                }
                return Ok(());
            }
            0x3 if stream == 1 => {
                return Err(
                    "a program answered, but not as a Rerun viewer (the call was reset)".into(),
                );
            }
            0x7 => {
                return Err(
                    "a program answered, but not as a Rerun viewer (it closed the connection)"
                        .into(),
                )
            }
            _ => {}
        }
    }
}

/// Appends one frame: 24-bit length, type, flags, 31-bit stream id, payload.
fn frame(out: &mut Vec<u8>, kind: u8, flags: u8, stream: u32, payload: &[u8]) {
    let n = payload.len() as u32;
    out.extend_from_slice(&n.to_be_bytes()[1..]);
    out.push(kind);
    out.push(flags);
    out.extend_from_slice(&(stream & 0x7fff_ffff).to_be_bytes());
    out.extend_from_slice(payload);
}

/// A string literal: 7-bit length prefix (no Huffman coding).
fn literal(out: &mut Vec<u8>, s: &str) {
    integer(out, s.len(), 7, 0);
    out.extend_from_slice(s.as_bytes());
}

/// An HPACK integer with an `n`-bit prefix and the `high` bits above it (RFC 7541 §5.1).
fn integer(out: &mut Vec<u8>, mut v: usize, n: u32, high: u8) {
    let max = (1usize << n) - 1;
    if v < max {
        out.push(high | v as u8);
        return;
    }
    out.push(high | max as u8);
    v -= max;
    while v >= 128 {
        out.push((v % 128) as u8 | 0x80);
        v /= 128;
    }
    out.push(v as u8);
}

/// The request's header block: indexed `:method: POST` and `:scheme: http`, the rest as
/// literals without indexing (static-table names where there is one).
fn request_headers(addr: &SocketAddr) -> Vec<u8> {
    let mut b = vec![0x83, 0x86];
    integer(&mut b, 4, 4, 0); // :path
    literal(&mut b, METHOD);
    integer(&mut b, 1, 4, 0); // :authority
    literal(&mut b, &addr.to_string());
    integer(&mut b, 31, 4, 0); // content-type
    literal(&mut b, "application/grpc");
    b.push(0); // a new name
    literal(&mut b, "te");
    literal(&mut b, "trailers");
    b
}

/// The header block of a HEADERS frame, without padding and priority fields.
fn header_block(flags: u8, payload: &[u8]) -> &[u8] {
    let mut p = payload;
    let mut pad = 0;
    if flags & 0x8 != 0 {
        pad = usize::from(p.first().copied().unwrap_or(0));
        p = p.get(1..).unwrap_or_default();
    }
    if flags & 0x20 != 0 {
        p = p.get(5..).unwrap_or_default();
    }
    p.get(..p.len().saturating_sub(pad)).unwrap_or_default()
}

/// An HTTP/2 frame: its type, flags, stream id and payload.
type Frame = (u8, u8, u32, Vec<u8>);

/// Reads one frame before `deadline`; None when the time is up or the peer closed.
fn read_frame(s: &mut TcpStream, deadline: Instant) -> Result<Option<Frame>, String> {
    let mut head = [0u8; 9];
    if !read_exact_by(s, &mut head, deadline)? {
        return Ok(None);
    }
    let len = u32::from_be_bytes([0, head[0], head[1], head[2]]) as usize;
    // a viewer's first frames are small; a huge length means it is not HTTP/2 at all
    if len > 1 << 20 {
        return Err(
            "a program answered, but not as a Rerun viewer (it does not speak HTTP/2)".into(),
        );
    }
    let stream = u32::from_be_bytes([head[5], head[6], head[7], head[8]]) & 0x7fff_ffff;
    let mut payload = vec![0u8; len];
    if !read_exact_by(s, &mut payload, deadline)? {
        return Ok(None);
    }
    Ok(Some((head[3], head[4], stream, payload)))
}

/// How often a wait for the viewer looks at the interrupt flag.
const POLL: Duration = Duration::from_millis(50);

/// Fills `buf` before `deadline`; false when the time is up or the peer closed first.
fn read_exact_by(s: &mut TcpStream, buf: &mut [u8], deadline: Instant) -> Result<bool, String> {
    let mut got = 0;
    while got < buf.len() {
        if hydropos_core::interrupt::interrupted() {
            return Err(format!(
                "{} while waiting for its answer",
                hydropos_core::interrupt::INTERRUPTED
            ));
        }
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Ok(false);
        }
        // in slices, so that Ctrl-C is seen within a moment
        s.set_read_timeout(Some(left.min(POLL)))
            .map_err(|e| e.to_string())?;
        match s.read(&mut buf[got..]) {
            Ok(0) => return Ok(false),
            Ok(n) => got += n,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                if Instant::now() >= deadline {
                    return Ok(false);
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e.to_string()),
        }
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::TcpListener;

    #[test]
    fn hpack_integers() {
        let mut b = Vec::new();
        integer(&mut b, 10, 5, 0);
        assert_eq!(b, [10]);
        b.clear();
        integer(&mut b, 1337, 5, 0);
        assert_eq!(b, [31, 154, 10]); // RFC 7541 C.1.2
        b.clear();
        integer(&mut b, 31, 4, 0);
        assert_eq!(b, [15, 16]);
    }

    #[test]
    fn a_silent_listener_is_reported_within_the_limit() {
        let l = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = l.local_addr().unwrap();
        let keep = std::thread::spawn(move || {
            // accept and hold the connection without a word
            let c = l.accept();
            std::thread::sleep(HANDSHAKE_TIMEOUT + Duration::from_secs(1));
            drop(c);
        });
        let t = Instant::now();
        let e = check_viewer(&addr).unwrap_err();
        assert!(e.contains("did not answer as a Rerun viewer"), "{e}");
        assert!(t.elapsed() < HANDSHAKE_TIMEOUT + Duration::from_millis(500));
        keep.join().unwrap();
    }

    #[test]
    fn a_program_that_answers_in_another_protocol_is_not_a_viewer() {
        let l = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = l.local_addr().unwrap();
        let t = std::thread::spawn(move || {
            let (mut c, _) = l.accept().unwrap();
            let mut buf = [0u8; 64];
            let _ = c.read(&mut buf);
            let _ = c.write_all(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n");
        });
        let e = check_viewer(&addr).unwrap_err();
        assert!(e.contains("not as a Rerun viewer"), "{e}");
        t.join().unwrap();
    }
}
