//! The live viewer: parsing its address, the gRPC sink to it, spawning one, and how to
//! install the matching version.

use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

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

fn grpc_sink(url: &str) -> Result<rerun::sink::GrpcSink, RecordError> {
    match url.parse::<rerun::external::re_uri::RedapUri>() {
        Ok(rerun::external::re_uri::RedapUri::Proxy(uri)) => Ok(rerun::sink::GrpcSink::new(uri)),
        _ => Err(RecordError::BadAddress(url.to_string())),
    }
}

/// Connects to a viewer listening at `addr` (probed first, so a viewer that is not there is
/// reported before the run): the sink and the address streamed to.
pub(super) fn connect(addr: &str) -> Result<(rerun::sink::GrpcSink, String), RecordError> {
    let (url, sock) = parse_viewer_addr(addr)?;
    if let Err(e) = TcpStream::connect_timeout(&sock, Duration::from_secs(2)) {
        return Err(RecordError::NotListening {
            addr: sock.to_string(),
            reason: e.to_string(),
            hint: install_hint(),
        });
    }
    Ok((grpc_sink(&url)?, sock.to_string()))
}

/// Starts a viewer from PATH on a port nobody holds (Rerun would take any program already
/// listening on its default port for a viewer and stream to it): the sink and its address.
pub(super) fn spawn() -> Result<(rerun::sink::GrpcSink, String), RecordError> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map_err(|e| RecordError::Spawn {
            reason: format!("no free port for the viewer: {e}"),
            hint: install_hint(),
        })?
        .port();
    let spawn_opts = rerun::SpawnOptions {
        port,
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
    let addr = format!("127.0.0.1:{}", info.port);
    Ok((grpc_sink(&format!("rerun+http://{addr}/proxy"))?, addr))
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
