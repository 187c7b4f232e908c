//! The live viewer: parsing its address, the gRPC sink to it, spawning one, and how to
//! install the matching version.

use std::net::{SocketAddr, ToSocketAddrs};
use std::time::{Duration, Instant};

use super::{RecordError, RERUN_VERSION};

/// Default port of a Rerun viewer's gRPC server.
pub const DEFAULT_PORT: u16 = 9876;

/// How to install the matching viewer.
pub fn install_hint() -> String {
    format!(
        "Install the matching Rerun viewer with `pip install rerun-sdk=={RERUN_VERSION}`, \
         for example `python3 -m venv .venv && .venv/bin/pip install rerun-sdk=={RERUN_VERSION}`, \
         and put .venv/bin on PATH."
    )
}

/// Parses `HOST:PORT`, `PORT` or `rerun+http://HOST:PORT/proxy` into the proxy URL and the
/// socket address to probe.
pub fn parse_viewer_addr(s: &str) -> Result<(String, SocketAddr), RecordError> {
    let bad = || RecordError::BadAddress(s.to_string());
    let hostport = if let Some(rest) = s
        .strip_prefix("rerun+http://")
        .or_else(|| s.strip_prefix("rerun+https://"))
        .or_else(|| s.strip_prefix("rerun://"))
    {
        rest.split('/').next().unwrap_or_default().to_string()
    } else if let Ok(port) = s.parse::<u16>() {
        format!("127.0.0.1:{port}")
    } else {
        s.to_string()
    };
    let addr = hostport
        .to_socket_addrs()
        .map_err(|_| bad())?
        .next()
        .ok_or_else(bad)?;
    Ok((format!("rerun+http://{hostport}/proxy"), addr))
}

pub(super) fn grpc_sink(url: &str) -> Result<rerun::sink::GrpcSink, RecordError> {
    match url.parse::<rerun::external::re_uri::RedapUri>() {
        Ok(rerun::external::re_uri::RedapUri::Proxy(uri)) => Ok(rerun::sink::GrpcSink::new(uri)),
        _ => Err(RecordError::BadAddress(url.to_string())),
    }
}

/// How long a spawned viewer may take to start and answer.
const SPAWN_TIMEOUT: Duration = Duration::from_secs(15);

/// Whether a window can be opened here.
fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// Starts a Rerun viewer from PATH, listening on 127.0.0.1 only (Rerun's default is every
/// interface) on 9876 or, when that port is taken by anything, on a free one (so the run is
/// never streamed into another program), and waits until it answers the handshake. Returns
/// its proxy URL, address and process id. The viewer is a window: without a display it is
/// refused here, before anything is started.
pub(super) fn spawn_viewer() -> Result<(String, SocketAddr, Option<u32>), RecordError> {
    let on_path = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("rerun").is_file()));
    if !on_path {
        return Err(RecordError::Spawn {
            reason: "the `rerun` program is not on PATH".into(),
            hint: install_hint(),
        });
    }
    if !has_display() {
        return Err(RecordError::Spawn {
            reason: "there is no display (neither DISPLAY nor WAYLAND_DISPLAY is set), so the \
                     viewer's window cannot open"
                .into(),
            hint: "Save the run with --record FILE and open it with `rerun FILE` where there \
                   is a display, or stream it with --connect HOST:PORT to a viewer running \
                   elsewhere."
                .into(),
        });
    }
    let spawn_opts = rerun::SpawnOptions {
        new: true,
        wait_for_bind: true,
        extra_args: vec!["--bind".into(), "127.0.0.1".into()],
        ..rerun::SpawnOptions::default()
    };
    let info = rerun::spawn(&spawn_opts).map_err(|e| RecordError::Spawn {
        reason: match &e {
            rerun::SpawnError::ExecutableNotFoundInPath { .. } => {
                "the `rerun` program is not on PATH".to_string()
            }
            other => other.to_string(),
        },
        hint: install_hint(),
    })?;
    let sock = SocketAddr::from(([127, 0, 0, 1], info.port));
    let deadline = Instant::now() + SPAWN_TIMEOUT;
    loop {
        match super::handshake::check_viewer(&sock) {
            Ok(()) => break,
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(250)),
            Err(e) => {
                return Err(RecordError::Spawn {
                    reason: format!(
                        "the viewer was started but does not answer at {sock} after {} s: {e}",
                        SPAWN_TIMEOUT.as_secs()
                    ),
                    hint: install_hint(),
                })
            }
        }
    }
    Ok((format!("rerun+http://{sock}/proxy"), sock, info.child_pid))
}

/// Parses a viewer address and checks with a real handshake that a Rerun viewer answers there
/// (within [`super::handshake::HANDSHAKE_TIMEOUT`]); returns the proxy URL and the socket address.
pub fn probe_viewer(addr: &str) -> Result<(String, SocketAddr), RecordError> {
    let (url, sock) = parse_viewer_addr(addr)?;
    super::handshake::check_viewer(&sock).map_err(|reason| RecordError::NotListening {
        addr: sock.to_string(),
        reason,
        hint: install_hint(),
    })?;
    Ok((url, sock))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viewer_addresses_parse() {
        let (url, a) = parse_viewer_addr("127.0.0.1:9876").unwrap();
        assert_eq!(url, "rerun+http://127.0.0.1:9876/proxy");
        assert_eq!(a.port(), 9876);
        let (url, _) = parse_viewer_addr("rerun+http://127.0.0.1:9000/proxy").unwrap();
        assert_eq!(url, "rerun+http://127.0.0.1:9000/proxy");
        let (_, a) = parse_viewer_addr("9100").unwrap();
        assert_eq!(a.port(), 9100);
        assert!(matches!(
            parse_viewer_addr("no port here"),
            Err(RecordError::BadAddress(_))
        ));
    }
}
