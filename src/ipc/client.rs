//! The client library: what `uprightctl` (and any program of a team's) uses to command the
//! daemon and read its status and telemetry.
//!
//! ```no_run
//! use std::time::Duration;
//! use upright::ipc::{CommandKind, WireDirection, client::DaemonClient};
//! let mut c = DaemonClient::connect("upright/")?;
//! let reply = c.request(CommandKind::StandUp, WireDirection::Auto, Duration::from_secs(1))?;
//! let status = c.status(Duration::from_secs(1))?;
//! # Ok::<(), upright::ipc::server::IpcError>(())
//! ```
//!
//! Not real-time: waits poll every 200 µs until their timeout.

use std::time::{Duration, Instant};

use iceoryx2::port::client::Client;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use super::server::{IpcError, node, service};
use super::{
    CommandKind, CommandReply, CommandRequest, PROTOCOL_VERSION, StatusMsg, TelemetryMsg,
    WireDirection, service_name,
};

const POLL: Duration = Duration::from_micros(200);

/// A connection to one daemon.
#[derive(Debug)]
pub struct DaemonClient {
    prefix: String,
    client: Client<ipc::Service, CommandRequest, (), CommandReply, ()>,
    status: Subscriber<ipc::Service, StatusMsg, ()>,
    next_id: u64,
    /// Kept last: ports must drop before their node.
    node: Node<ipc::Service>,
}

/// Whether an iceoryx2 open error means "the service does not exist".
fn missing(e: &impl core::fmt::Debug) -> bool {
    format!("{e:?}").contains("DoesNotExist")
}

impl DaemonClient {
    /// Connects to the daemon serving `prefix`; [`IpcError::NoDaemon`] if there is none.
    pub fn connect(prefix: &str) -> Result<DaemonClient, IpcError> {
        let node = node(&format!("uprightctl-{}", std::process::id()))?;
        let no_daemon = |s: &str| IpcError::NoDaemon {
            prefix: prefix.to_string(),
            service: service_name(prefix, s),
        };
        let command = node
            .service_builder(&service(prefix, "command")?)
            .request_response::<CommandRequest, CommandReply>()
            .open()
            .map_err(|e| {
                if missing(&e) {
                    no_daemon("command")
                } else {
                    IpcError::iceoryx("open the command service", e)
                }
            })?;
        let client = command
            .client_builder()
            .create()
            .map_err(|e| IpcError::iceoryx("command client", e))?;
        let status = node
            .service_builder(&service(prefix, "status")?)
            .publish_subscribe::<StatusMsg>()
            .open()
            .map_err(|e| {
                if missing(&e) {
                    no_daemon("status")
                } else {
                    IpcError::iceoryx("open the status service", e)
                }
            })?
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::iceoryx("status subscriber", e))?;
        Ok(DaemonClient {
            prefix: prefix.to_string(),
            client,
            status,
            next_id: u64::from(std::process::id()) << 32,
            node,
        })
    }

    /// Sends a command and waits up to `timeout` for the reply.
    pub fn request(
        &mut self,
        kind: CommandKind,
        direction: WireDirection,
        timeout: Duration,
    ) -> Result<CommandReply, IpcError> {
        self.next_id += 1;
        let mut request = CommandRequest::new(kind, direction, self.next_id);
        request.version = PROTOCOL_VERSION;
        self.request_raw(request, timeout)
    }

    /// Sends `request` as it is (codes unchecked: for tests of the daemon's checks).
    pub fn request_raw(
        &mut self,
        request: CommandRequest,
        timeout: Duration,
    ) -> Result<CommandReply, IpcError> {
        let deadline = Instant::now() + timeout;
        let pending = self
            .client
            .send_copy(request)
            .map_err(|e| IpcError::iceoryx("send the command", e))?;
        loop {
            match pending.receive() {
                Ok(Some(reply)) if reply.payload().id == request.id => return Ok(*reply.payload()),
                Ok(_) => {}
                Err(e) => return Err(IpcError::iceoryx("receive the reply", e)),
            }
            if Instant::now() >= deadline {
                return Err(IpcError::NoDaemon {
                    prefix: self.prefix.clone(),
                    service: format!(
                        "{} (no reply within {timeout:?})",
                        service_name(&self.prefix, "command")
                    ),
                });
            }
            std::thread::sleep(POLL);
        }
    }

    /// The newest status, waiting up to `timeout` for one to arrive.
    pub fn status(&self, timeout: Duration) -> Result<StatusMsg, IpcError> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(s) = self.latest_status()? {
                return Ok(s);
            }
            if Instant::now() >= deadline {
                return Err(IpcError::NoDaemon {
                    prefix: self.prefix.clone(),
                    service: format!(
                        "{} (no status within {timeout:?})",
                        service_name(&self.prefix, "status")
                    ),
                });
            }
            std::thread::sleep(POLL);
        }
    }

    /// The newest status received since the last call, if any (never waits).
    pub fn latest_status(&self) -> Result<Option<StatusMsg>, IpcError> {
        let mut latest = None;
        loop {
            match self.status.receive() {
                Ok(Some(s)) => latest = Some(*s.payload()),
                Ok(None) => return Ok(latest),
                Err(e) => return Err(IpcError::iceoryx("receive status", e)),
            }
        }
    }

    /// A telemetry subscription (every tick; see [`super::server::TELEMETRY_BUFFER`]).
    pub fn telemetry(&self) -> Result<TelemetryStream, IpcError> {
        let subscriber = self
            .node
            .service_builder(&service(&self.prefix, "telemetry")?)
            .publish_subscribe::<TelemetryMsg>()
            .open()
            .map_err(|e| IpcError::iceoryx("open the telemetry service", e))?
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::iceoryx("telemetry subscriber", e))?;
        Ok(TelemetryStream { subscriber })
    }
}

/// Telemetry samples as they arrive.
#[derive(Debug)]
pub struct TelemetryStream {
    subscriber: Subscriber<ipc::Service, TelemetryMsg, ()>,
}

impl TelemetryStream {
    /// Appends every sample received since the last call to `out`; returns how many.
    pub fn drain(&self, out: &mut Vec<TelemetryMsg>) -> Result<usize, IpcError> {
        let mut n = 0;
        loop {
            match self.subscriber.receive() {
                Ok(Some(s)) => {
                    out.push(*s.payload());
                    n += 1;
                }
                Ok(None) => return Ok(n),
                Err(e) => return Err(IpcError::iceoryx("receive telemetry", e)),
            }
        }
    }
}
