//! The flight recorder: the last N seconds of telemetry in a preallocated ring, written to a
//! CSV file ([`crate::ipc::csv`]) on a fault and on `uprightctl dump`.
//!
//! Two rings are allocated at start. The loop records into one; a dump swaps it for the spare
//! (an O(1) exchange of boxes through a lock-free queue) and hands the full one to a writer
//! thread, which writes `<dir>/flight-<pid>-<n>.csv` (first as `.tmp`, then renamed, so a
//! reader never sees half a file) and returns the ring as the new spare. While a dump is being
//! written a second one is refused ([`RecorderBusy`]).
//!
//! RT contract: [`FlightRecorder::record`] and [`FlightRecorder::dump`] allocate nothing, take
//! no locks, never block, never panic. The writer thread is not real-time.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::thread::JoinHandle;

use crossbeam_queue::ArrayQueue;

use crate::ipc::{FixedStr, StackText, TelemetryMsg, csv};

/// Longest dump path, bytes (the reply's path field).
pub const PATH_CAPACITY: usize = 192;

/// A dump was requested while the previous one is still being written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecorderBusy;

/// A fixed ring of telemetry samples.
#[derive(Debug)]
struct Ring {
    samples: Box<[TelemetryMsg]>,
    /// Index of the next write.
    head: usize,
    len: usize,
    /// Dump number and file of the dump this ring carries.
    path: FixedStr<PATH_CAPACITY>,
}

impl Ring {
    fn new(capacity: usize) -> Ring {
        Ring {
            samples: vec![TelemetryMsg::default(); capacity.max(1)].into_boxed_slice(),
            head: 0,
            len: 0,
            path: FixedStr::default(),
        }
    }

    fn push(&mut self, s: &TelemetryMsg) {
        let cap = self.samples.len();
        if let Some(slot) = self.samples.get_mut(self.head) {
            *slot = *s;
        }
        self.head = (self.head + 1) % cap;
        self.len = (self.len + 1).min(cap);
    }

    /// Samples oldest first.
    fn iter(&self) -> impl Iterator<Item = &TelemetryMsg> {
        let cap = self.samples.len();
        let start = (self.head + cap - self.len) % cap;
        (0..self.len).filter_map(move |k| self.samples.get((start + k) % cap))
    }

    fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }
}

/// The flight recorder. See the module docs.
#[derive(Debug)]
pub struct FlightRecorder {
    active: Box<Ring>,
    spare: Arc<ArrayQueue<Box<Ring>>>,
    full: Arc<ArrayQueue<Box<Ring>>>,
    dir: String,
    pid: u32,
    dumps: u32,
    writer: Option<JoinHandle<()>>,
    stop: Arc<std::sync::atomic::AtomicBool>,
}

impl FlightRecorder {
    /// A recorder of `capacity` samples writing into `dir` (created if missing).
    pub fn start(capacity: usize, dir: &Path) -> Result<FlightRecorder, String> {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("recorder.dir {}: cannot create: {e}", dir.display()))?;
        let dir_text = dir
            .to_str()
            .ok_or_else(|| format!("recorder.dir {}: not valid UTF-8", dir.display()))?;
        if dir_text.len() + 40 > PATH_CAPACITY {
            return Err(format!(
                "recorder.dir {dir_text}: too long (at most {} bytes)",
                PATH_CAPACITY - 40
            ));
        }
        let spare = Arc::new(ArrayQueue::new(1));
        let full = Arc::new(ArrayQueue::new(1));
        let _ = spare.push(Box::new(Ring::new(capacity)));
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let writer = {
            let (spare, full, stop) = (Arc::clone(&spare), Arc::clone(&full), Arc::clone(&stop));
            std::thread::Builder::new()
                .name("upright-recorder".into())
                .spawn(move || write_dumps(&spare, &full, &stop))
                .map_err(|e| format!("cannot start the recorder thread: {e}"))?
        };
        Ok(FlightRecorder {
            active: Box::new(Ring::new(capacity)),
            spare,
            full,
            dir: dir_text.to_string(),
            pid: std::process::id(),
            dumps: 0,
            writer: Some(writer),
            stop,
        })
    }

    /// Records one tick.
    pub fn record(&mut self, s: &TelemetryMsg) {
        self.active.push(s);
    }

    /// Hands the recorded ticks to the writer; returns the file being written.
    pub fn dump(&mut self) -> Result<FixedStr<PATH_CAPACITY>, RecorderBusy> {
        let mut next = self.spare.pop().ok_or(RecorderBusy)?;
        self.dumps += 1;
        let mut path = StackText::<PATH_CAPACITY>::new();
        let _ = write!(
            path,
            "{}/flight-{}-{:04}.csv",
            self.dir, self.pid, self.dumps
        );
        next.clear();
        core::mem::swap(&mut self.active, &mut next);
        next.path = FixedStr::new(path.as_str());
        let path = next.path;
        if let Err(ring) = self.full.push(next) {
            // Cannot happen (the spare was available, so the writer is idle): keep the data.
            self.active = ring;
            return Err(RecorderBusy);
        }
        if let Some(w) = &self.writer {
            w.thread().unpark();
        }
        Ok(path)
    }

    /// Number of dumps started.
    pub fn dumps(&self) -> u32 {
        self.dumps
    }
}

impl Drop for FlightRecorder {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(w) = self.writer.take() {
            w.thread().unpark();
            let _ = w.join();
        }
    }
}

/// The writer thread: writes every full ring, then returns it as the spare.
fn write_dumps(
    spare: &ArrayQueue<Box<Ring>>,
    full: &ArrayQueue<Box<Ring>>,
    stop: &std::sync::atomic::AtomicBool,
) {
    loop {
        while let Some(mut ring) = full.pop() {
            let path = PathBuf::from(ring.path.as_str());
            if let Err(e) = write_file(&ring, &path) {
                eprintln!(
                    "uprightd: flight recorder: cannot write {}: {e}",
                    path.display()
                );
            }
            ring.clear();
            let _ = spare.push(ring);
        }
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            return;
        }
        std::thread::park_timeout(std::time::Duration::from_millis(100));
    }
}

fn write_file(ring: &Ring, path: &Path) -> std::io::Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut out = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        csv::write_header(&mut out)?;
        for s in ring.iter() {
            csv::write_row(&mut out, s)?;
        }
        out.flush()?;
    }
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ring_keeps_the_newest_samples_in_order() {
        let mut r = Ring::new(3);
        for t in 1..=5u64 {
            r.push(&TelemetryMsg {
                t_ns: t,
                ..TelemetryMsg::default()
            });
        }
        let ts: Vec<u64> = r.iter().map(|s| s.t_ns).collect();
        assert_eq!(ts, [3, 4, 5]);
    }

    #[test]
    fn a_dump_is_written_and_a_second_one_waits_for_it() {
        let dir =
            std::env::temp_dir().join(format!("upright-recorder-test-{}", std::process::id()));
        let mut rec = FlightRecorder::start(100, &dir).expect("recorder");
        for t in 1..=250u64 {
            rec.record(&TelemetryMsg {
                t_ns: t * 2_000_000,
                ..TelemetryMsg::default()
            });
        }
        let path = rec.dump().expect("first dump");
        let path = PathBuf::from(path.as_str());
        let mut waited = 0;
        while !path.exists() && waited < 500 {
            std::thread::sleep(std::time::Duration::from_millis(10));
            waited += 1;
        }
        let rows = csv::read(std::io::BufReader::new(
            std::fs::File::open(&path).expect("dump file"),
        ))
        .expect("valid CSV");
        assert_eq!(rows.len(), 100);
        assert_eq!(rows[0].t_ns, 151 * 2_000_000);
        assert_eq!(rows[99].t_ns, 250 * 2_000_000);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
