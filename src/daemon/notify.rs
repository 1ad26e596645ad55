//! systemd service notification (`sd_notify(3)` protocol), implemented on a `UnixDatagram`.
//!
//! The unit is `Type=notify` with `WatchdogSec=`: the daemon sends `READY=1` once its loop runs,
//! `WATCHDOG=1` at least every half [`Notifier::watchdog_interval`], `STATUS=...` for
//! `systemctl status`, and `STOPPING=1` when it starts sitting down on SIGTERM.
//!
//! # Environment
//! `$NOTIFY_SOCKET` (a path, or `@name` for an abstract socket; `vsock:` addresses are not
//! supported), `$WATCHDOG_USEC` (µs) and `$WATCHDOG_PID` (the watchdog applies only if it names
//! this process). Outside systemd there is no `$NOTIFY_SOCKET` and [`Notifier::from_env`] gives
//! `None`: the daemon runs the same, unsupervised.
//!
//! # RT contract
//! The socket is non-blocking, so no send ever blocks: a full systemd queue gives
//! [`std::io::ErrorKind::WouldBlock`]. [`Notifier::watchdog`], [`Notifier::ready`] and
//! [`Notifier::stopping`] send static byte strings and allocate nothing: the loop thread may call
//! `watchdog()`. [`Notifier::status`] formats its message and allocates: call it off the loop
//! thread, or rarely.
//!
//! # Failure behaviour
//! Every send returns its `io::Error`; nothing here panics. The caller logs a failed send and
//! runs on: systemd then restarts the service when the watchdog expires, which is the point.

use std::ffi::OsStr;
use std::io;
use std::os::linux::net::SocketAddrExt;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::net::{SocketAddr, UnixDatagram};
use std::path::Path;
use std::time::Duration;

/// Sends sd_notify datagrams to the service manager's socket.
#[derive(Debug)]
pub struct Notifier {
    socket: UnixDatagram,
    addr: SocketAddr,
}

impl Notifier {
    /// A notifier for `$NOTIFY_SOCKET`, or `None` if it is unset, empty, neither an absolute
    /// path nor `@name`, or no socket could be created.
    pub fn from_env() -> Option<Notifier> {
        let name = std::env::var_os("NOTIFY_SOCKET")?;
        Notifier::from_socket_name(&name).ok()
    }

    /// A notifier for a `$NOTIFY_SOCKET`-style name: an absolute path, or `@name` for a Linux
    /// abstract socket.
    pub fn from_socket_name(name: &OsStr) -> io::Result<Notifier> {
        let bytes = name.as_bytes();
        let addr = match bytes.first() {
            Some(b'@') => SocketAddr::from_abstract_name(bytes.get(1..).unwrap_or_default())?,
            Some(b'/') => SocketAddr::from_pathname(Path::new(name))?,
            _ => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "NOTIFY_SOCKET must be an absolute path or @abstract-name",
                ));
            }
        };
        Notifier::for_addr(addr)
    }

    /// A notifier for the datagram socket bound at `path`.
    pub fn from_path(path: impl AsRef<Path>) -> io::Result<Notifier> {
        Notifier::for_addr(SocketAddr::from_pathname(path)?)
    }

    fn for_addr(addr: SocketAddr) -> io::Result<Notifier> {
        let socket = UnixDatagram::unbound()?;
        socket.set_nonblocking(true)?;
        Ok(Notifier { socket, addr })
    }

    /// Sends one raw notification (newline-separated `KEY=value` assignments). The address is
    /// resolved on each send, as `sd_notify` does, so a re-executed systemd is still reached.
    /// Allocation-free, never blocks.
    pub fn send(&self, state: &[u8]) -> io::Result<()> {
        let sent = self.socket.send_to_addr(state, &self.addr)?;
        if sent == state.len() {
            Ok(())
        } else {
            Err(io::Error::new(
                io::ErrorKind::WriteZero,
                "notification datagram truncated",
            ))
        }
    }

    /// `READY=1`: start-up finished. Allocation-free.
    pub fn ready(&self) -> io::Result<()> {
        self.send(b"READY=1")
    }

    /// `WATCHDOG=1`: the loop is alive. Allocation-free and non-blocking: RT-safe.
    pub fn watchdog(&self) -> io::Result<()> {
        self.send(b"WATCHDOG=1")
    }

    /// `STOPPING=1`: shutting down (sitting down). Allocation-free.
    pub fn stopping(&self) -> io::Result<()> {
        self.send(b"STOPPING=1")
    }

    /// `STATUS=<text>`, shown by `systemctl status`; newlines in `text` become spaces, so it
    /// cannot inject other assignments. Allocates (not for the loop thread).
    pub fn status(&self, text: &str) -> io::Result<()> {
        let mut msg = String::with_capacity("STATUS=".len() + text.len());
        msg.push_str("STATUS=");
        msg.extend(text.chars().map(|c| if c == '\n' { ' ' } else { c }));
        self.send(msg.as_bytes())
    }

    /// The watchdog interval systemd expects `WATCHDOG=1` within (`$WATCHDOG_USEC`), if the
    /// watchdog is enabled for this process (`$WATCHDOG_PID` unset or equal to our pid). Send
    /// `WATCHDOG=1` at least every half of it.
    pub fn watchdog_interval(&self) -> Option<Duration> {
        watchdog_from(
            std::env::var_os("WATCHDOG_USEC").as_deref(),
            std::env::var_os("WATCHDOG_PID").as_deref(),
            std::process::id(),
        )
    }
}

/// The watchdog interval from `$WATCHDOG_USEC` and `$WATCHDOG_PID` values.
fn watchdog_from(usec: Option<&OsStr>, pid: Option<&OsStr>, own_pid: u32) -> Option<Duration> {
    let parse = |v: &OsStr| v.to_str()?.trim().parse::<u64>().ok();
    if let Some(pid) = pid
        && parse(pid)? != u64::from(own_pid)
    {
        return None;
    }
    let usec = parse(usec?)?;
    (usec > 0).then(|| Duration::from_micros(usec))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory under the system temp dir, removed on drop.
    struct TempDir(std::path::PathBuf);

    impl TempDir {
        fn new(tag: &str) -> TempDir {
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos());
            let dir =
                std::env::temp_dir().join(format!("upright-{tag}-{}-{nanos}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn recv(server: &UnixDatagram) -> String {
        let mut buf = [0u8; 256];
        let n = server.recv(&mut buf).unwrap();
        String::from_utf8(buf[..n].to_vec()).unwrap()
    }

    fn exchange(server: &UnixDatagram, notifier: &Notifier) {
        server
            .set_read_timeout(Some(Duration::from_secs(10)))
            .unwrap();
        notifier.ready().unwrap();
        assert_eq!(recv(server), "READY=1");
        notifier.watchdog().unwrap();
        assert_eq!(recv(server), "WATCHDOG=1");
        notifier.status("standing\nREADY=0, 500 Hz").unwrap();
        assert_eq!(recv(server), "STATUS=standing READY=0, 500 Hz");
        notifier.stopping().unwrap();
        assert_eq!(recv(server), "STOPPING=1");
    }

    #[test]
    fn sends_to_a_path_socket() {
        let dir = TempDir::new("notify");
        let path = dir.0.join("notify.sock");
        let server = UnixDatagram::bind(&path).unwrap();
        exchange(&server, &Notifier::from_path(&path).unwrap());
        exchange(
            &server,
            &Notifier::from_socket_name(path.as_os_str()).unwrap(),
        );
    }

    #[test]
    fn sends_to_an_abstract_socket() {
        let name = format!("upright-notify-test-{}", std::process::id());
        let server =
            UnixDatagram::bind_addr(&SocketAddr::from_abstract_name(&name).unwrap()).unwrap();
        let notifier = Notifier::from_socket_name(OsStr::new(&format!("@{name}"))).unwrap();
        exchange(&server, &notifier);
    }

    #[test]
    fn send_errors_are_returned() {
        let dir = TempDir::new("notify-gone");
        let notifier = Notifier::from_path(dir.0.join("nobody-listens.sock")).unwrap();
        assert!(notifier.ready().is_err());
        assert!(notifier.watchdog().is_err());
        for bad in ["", "relative/notify.sock", "vsock:2:1234"] {
            let err = Notifier::from_socket_name(OsStr::new(bad)).unwrap_err();
            assert_eq!(err.kind(), io::ErrorKind::InvalidInput, "{bad:?}");
        }
    }

    #[test]
    fn watchdog_interval_respects_pid() {
        let s = |v: &'static str| Some(OsStr::new(v));
        assert_eq!(
            watchdog_from(s("2000000"), None, 42),
            Some(Duration::from_secs(2))
        );
        assert_eq!(
            watchdog_from(s("2000000"), s("42"), 42),
            Some(Duration::from_secs(2))
        );
        assert_eq!(watchdog_from(s("2000000"), s("43"), 42), None);
        assert_eq!(watchdog_from(s("2000000"), s("x"), 42), None);
        assert_eq!(watchdog_from(None, s("42"), 42), None);
        assert_eq!(watchdog_from(s("0"), None, 42), None);
        assert_eq!(watchdog_from(s("soon"), None, 42), None);
    }
}
