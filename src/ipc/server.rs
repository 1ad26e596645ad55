//! The daemon's side of the IPC contract: the `command` server and the `status` and
//! `telemetry` publishers, on one iceoryx2 node, served by an IPC thread next to the loop.
//!
//! One daemon per prefix: the command service allows a single server, so a second daemon on
//! the same prefix fails at start with [`IpcError::AlreadyRunning`]. Resources of daemons that
//! died without cleaning up are removed first (iceoryx2's dead-node cleanup).
//!
//! Why a thread: iceoryx2 0.10 allocates a small reference-counted control block for every
//! loaned sample, request and response (`ChunkMutSharedState::new` → `Rc::new`), so the loop
//! cannot touch its ports without allocating. The IPC thread ([`IpcBridge`]) owns the ports
//! and polls them every [`IPC_POLL`]; the loop exchanges plain `Copy` messages with it through
//! preallocated lock-free queues: requests in, replies, telemetry and status out.
//!
//! RT contract: [`IpcBridge::poll_commands`], [`IpcBridge::publish_status`] and
//! [`IpcBridge::publish_telemetry`] (the loop's side) allocate nothing, take no locks, never
//! block. A full queue drops the oldest telemetry or status sample; requests beyond
//! [`MAX_PENDING`] in flight are answered `busy` by the IPC thread itself.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam_queue::ArrayQueue;
use iceoryx2::active_request::ActiveRequest;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;

use super::{
    CommandReply, CommandRequest, FixedStr, PROTOCOL_VERSION, ReplyCode, StatusMsg, TelemetryMsg,
    service_name,
};

/// How often the IPC thread polls its ports and queues.
pub const IPC_POLL: Duration = Duration::from_micros(250);
/// Requests the loop may have in flight (more are answered `busy` at once).
pub const MAX_PENDING: usize = 16;
/// Telemetry samples queued between the loop and the IPC thread (128 ms at 500 Hz).
const TELEMETRY_QUEUE: usize = 64;

/// An IPC setup failure.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// Another daemon serves this prefix.
    #[error(
        "another uprightd already serves the prefix {prefix:?} (its command service has a server); stop it or choose another [daemon] prefix"
    )]
    AlreadyRunning {
        /// The prefix.
        prefix: String,
    },
    /// No daemon serves this prefix.
    #[error("no uprightd is running on prefix {prefix:?} ({service} does not exist)")]
    NoDaemon {
        /// The prefix.
        prefix: String,
        /// The missing service.
        service: String,
    },
    /// Anything else iceoryx2 refused.
    #[error("iceoryx2: {what}: {detail}")]
    Iceoryx {
        /// What was being done.
        what: String,
        /// iceoryx2's error.
        detail: String,
    },
}

impl IpcError {
    /// An iceoryx2 error while doing `what`.
    pub fn iceoryx(what: impl Into<String>, detail: impl core::fmt::Debug) -> IpcError {
        IpcError::Iceoryx {
            what: what.into(),
            detail: format!("{detail:?}"),
        }
    }
}

/// A valid iceoryx2 service name for `service` under `prefix`.
pub fn service(prefix: &str, service: &str) -> Result<ServiceName, IpcError> {
    let name = service_name(prefix, service);
    ServiceName::new(&name).map_err(|e| IpcError::iceoryx(format!("service name {name:?}"), e))
}

/// An iceoryx2 node that leaves signal handling to us, after removing dead nodes' resources.
pub fn node(name: &str) -> Result<Node<ipc::Service>, IpcError> {
    // iceoryx2 warns on stdout that no config file was loaded: its defaults are what we use.
    set_log_level(LogLevel::Error);
    let node_name =
        NodeName::new(name).map_err(|e| IpcError::iceoryx(format!("node name {name:?}"), e))?;
    let node = NodeBuilder::new()
        .name(&node_name)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| IpcError::iceoryx("create node", e))?;
    node.try_cleanup_dead_nodes();
    Ok(node)
}

/// Subscriber buffer of the telemetry service, samples (a client polling every 100 ms at
/// 500 Hz loses nothing).
pub const TELEMETRY_BUFFER: usize = 128;

/// The daemon's iceoryx2 ports (owned by the IPC thread).
#[derive(Debug)]
struct DaemonPorts {
    server: Server<ipc::Service, CommandRequest, (), CommandReply, ()>,
    status: Publisher<ipc::Service, StatusMsg, ()>,
    telemetry: Publisher<ipc::Service, TelemetryMsg, ()>,
    /// Kept last: ports must drop before their node.
    _node: Node<ipc::Service>,
}

impl DaemonPorts {
    /// Creates the services under `prefix` and the daemon's ports.
    fn open(prefix: &str) -> Result<DaemonPorts, IpcError> {
        let node = node("uprightd")?;
        let command = node
            .service_builder(&service(prefix, "command")?)
            .request_response::<CommandRequest, CommandReply>()
            .max_servers(1)
            .max_clients(16)
            .open_or_create()
            .map_err(|e| IpcError::iceoryx("command service", e))?;
        let server = command.server_builder().create().map_err(|e| {
            if format!("{e:?}").contains("ExceedsMaxSupportedServers") {
                IpcError::AlreadyRunning {
                    prefix: prefix.to_string(),
                }
            } else {
                IpcError::iceoryx("command server", e)
            }
        })?;
        let status = node
            .service_builder(&service(prefix, "status")?)
            .publish_subscribe::<StatusMsg>()
            .max_publishers(1)
            .history_size(1)
            .subscriber_max_buffer_size(4)
            .open_or_create()
            .map_err(|e| IpcError::iceoryx("status service", e))?
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::iceoryx("status publisher", e))?;
        let telemetry = node
            .service_builder(&service(prefix, "telemetry")?)
            .publish_subscribe::<TelemetryMsg>()
            .max_publishers(1)
            .subscriber_max_buffer_size(TELEMETRY_BUFFER)
            .open_or_create()
            .map_err(|e| IpcError::iceoryx("telemetry service", e))?
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::iceoryx("telemetry publisher", e))?;
        Ok(DaemonPorts {
            server,
            status,
            telemetry,
            _node: node,
        })
    }

    /// Publishes one sample of `T` (a failure to publish is dropped: nobody can act on it).
    fn publish<T: core::fmt::Debug + Copy + ZeroCopySend>(
        publisher: &Publisher<ipc::Service, T, ()>,
        msg: &T,
    ) {
        if let Ok(sample) = publisher.loan_uninit() {
            let _ = sample.write_payload(*msg).send();
        }
    }
}

type Request = ActiveRequest<ipc::Service, CommandRequest, (), CommandReply, ()>;

/// The queues between the loop and the IPC thread.
#[derive(Debug)]
struct Queues {
    requests: ArrayQueue<(u64, CommandRequest)>,
    replies: ArrayQueue<(u64, CommandReply)>,
    telemetry: ArrayQueue<TelemetryMsg>,
    status: ArrayQueue<StatusMsg>,
    stop: AtomicBool,
}

/// The loop's side of the IPC thread. See the module docs.
#[derive(Debug)]
pub struct IpcBridge {
    queues: Arc<Queues>,
    thread: Option<JoinHandle<()>>,
}

impl IpcBridge {
    /// Starts the IPC thread with the services under `prefix`; fails (e.g.
    /// [`IpcError::AlreadyRunning`]) before returning if the ports cannot be made.
    pub fn start(prefix: &str) -> Result<IpcBridge, IpcError> {
        let queues = Arc::new(Queues {
            requests: ArrayQueue::new(MAX_PENDING),
            replies: ArrayQueue::new(MAX_PENDING),
            telemetry: ArrayQueue::new(TELEMETRY_QUEUE),
            status: ArrayQueue::new(4),
            stop: AtomicBool::new(false),
        });
        let (ready_tx, ready_rx) = mpsc::channel();
        let thread = {
            let queues = Arc::clone(&queues);
            let prefix = prefix.to_string();
            std::thread::Builder::new()
                .name("upright-ipc".into())
                .spawn(move || match DaemonPorts::open(&prefix) {
                    Ok(ports) => {
                        let _ = ready_tx.send(Ok(()));
                        serve(&ports, &queues);
                    }
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                    }
                })
                .map_err(|e| IpcError::iceoryx("start the IPC thread", e))?
        };
        match ready_rx.recv() {
            Ok(Ok(())) => Ok(IpcBridge {
                queues,
                thread: Some(thread),
            }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => Err(IpcError::iceoryx(
                "start the IPC thread",
                "it ended at once",
            )),
        }
    }

    /// Answers every request that has arrived with `handle`'s reply; returns how many.
    pub fn poll_commands(&self, mut handle: impl FnMut(&CommandRequest) -> CommandReply) -> u32 {
        let mut served = 0;
        while let Some((token, request)) = self.queues.requests.pop() {
            // The reply queue has room: it is as deep as the number of requests in flight.
            let _ = self.queues.replies.push((token, handle(&request)));
            served += 1;
        }
        served
    }

    /// Queues one status sample for publishing.
    pub fn publish_status(&self, msg: &StatusMsg) {
        self.queues.status.force_push(*msg);
    }

    /// Queues one telemetry sample for publishing.
    pub fn publish_telemetry(&self, msg: &TelemetryMsg) {
        self.queues.telemetry.force_push(*msg);
    }
}

impl Drop for IpcBridge {
    fn drop(&mut self) {
        self.queues.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A reply the IPC thread gives by itself (too many requests in flight).
fn busy_reply(request: &CommandRequest) -> CommandReply {
    CommandReply {
        version: PROTOCOL_VERSION,
        code: ReplyCode::Busy as u32,
        id: request.id,
        attempts: 0,
        faults: 0,
        path: FixedStr::default(),
    }
}

/// The IPC thread: forwards requests and replies, publishes telemetry and status.
fn serve(ports: &DaemonPorts, queues: &Queues) {
    let mut pending: Vec<(u64, Request)> = Vec::with_capacity(MAX_PENDING);
    let mut next_token: u64 = 0;
    while !queues.stop.load(Ordering::Relaxed) {
        while let Ok(Some(request)) = ports.server.receive() {
            let payload = *request.payload();
            next_token += 1;
            if pending.len() < MAX_PENDING && queues.requests.push((next_token, payload)).is_ok() {
                pending.push((next_token, request));
            } else {
                let _ = request.send_copy(busy_reply(&payload));
            }
        }
        while let Some((token, reply)) = queues.replies.pop() {
            if let Some(k) = pending.iter().position(|(t, _)| *t == token) {
                let (_, request) = pending.swap_remove(k);
                let _ = request.send_copy(reply);
            }
        }
        while let Some(t) = queues.telemetry.pop() {
            DaemonPorts::publish(&ports.telemetry, &t);
        }
        while let Some(s) = queues.status.pop() {
            DaemonPorts::publish(&ports.status, &s);
        }
        std::thread::sleep(IPC_POLL);
    }
}
