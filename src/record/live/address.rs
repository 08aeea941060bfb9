//! The live server's addresses: the default, the one a client on this machine connects to,
//! the host name other machines use, and the `--speed` values.

use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};

/// The default `--live` address: loopback only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// The address a client on this machine connects to for a server bound to `addr`: `addr`
/// itself, or loopback (same family and port) when `addr` is unspecified (all interfaces).
pub fn connectable(addr: SocketAddr) -> SocketAddr {
    match addr.ip() {
        IpAddr::V4(ip) if ip.is_unspecified() => {
            SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), addr.port())
        }
        IpAddr::V6(ip) if ip.is_unspecified() => {
            SocketAddr::new(IpAddr::V6(Ipv6Addr::LOCALHOST), addr.port())
        }
        _ => addr,
    }
}

/// This machine's host name, if it has one (for the address other machines connect to).
pub fn host_name() -> Option<String> {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname writes at most that many bytes.
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    if rc != 0 {
        return None;
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let name = String::from_utf8_lossy(&buf[..end]).trim().to_string();
    (!name.is_empty()).then_some(name)
}

/// The slowest `--speed`: a simulated second every 1000 real seconds.
pub const MIN_SPEED: f64 = 1e-3;
/// The fastest numeric `--speed`; `max` runs unpaced.
pub const MAX_SPEED: f64 = 1e6;

/// Parses a `--speed` value: a number in [[`MIN_SPEED`], [`MAX_SPEED`]] (simulated time = real
/// time × X), or `max` (also `inf`, `unlimited`): as fast as it runs.
pub fn parse_speed(s: &str) -> std::result::Result<Option<f64>, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "max" | "inf" | "unlimited" => Ok(None),
        t => match t.parse::<f64>() {
            Ok(x) if (MIN_SPEED..=MAX_SPEED).contains(&x) => Ok(Some(x)),
            Ok(x) if x == f64::INFINITY => Ok(None),
            _ => Err(format!(
                "expected a number from {MIN_SPEED} to {MAX_SPEED:.0} (× real time) or max, not {s:?}"
            )),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_server_on_all_interfaces_gives_a_connectable_address() {
        let any: SocketAddr = "0.0.0.0:8765".parse().unwrap();
        assert_eq!(connectable(any).to_string(), "127.0.0.1:8765");
        let any6: SocketAddr = "[::]:9".parse().unwrap();
        assert_eq!(connectable(any6).to_string(), "[::1]:9");
        let one: SocketAddr = "192.168.1.5:1".parse().unwrap();
        assert_eq!(connectable(one), one);
    }

    #[test]
    fn speeds_parse() {
        assert_eq!(parse_speed("1"), Ok(Some(1.0)));
        assert_eq!(parse_speed("0.5"), Ok(Some(0.5)));
        assert_eq!(parse_speed("max"), Ok(None));
        assert_eq!(parse_speed("inf"), Ok(None));
        assert_eq!(parse_speed("0.001"), Ok(Some(0.001)));
        assert_eq!(parse_speed("1e6"), Ok(Some(1e6)));
        for bad in ["0", "-1", "nan", "fast", "", "1e-300", "0.0009", "2e6"] {
            assert!(parse_speed(bad).is_err(), "{bad}");
        }
    }
}
