//! The `uprightd` process harness of the end-to-end tests: a daemon with its own service
//! prefix and temporary directory, talked to by the real `uprightctl`, killed and removed on
//! drop (also when the test fails).

use std::path::PathBuf;
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use serde_json::Value;

pub const UPRIGHTD: &str = env!("CARGO_BIN_EXE_uprightd");
pub const UPRIGHTCTL: &str = env!("CARGO_BIN_EXE_uprightctl");

/// The end-to-end tests of one test binary run one at a time: each daemon (and virtual robot)
/// runs several busy threads (loop, simulator, IPC), and the watchdog limits of the tests' configs
/// (100 ms) are about what two shared cores keep for one of them at a time.
static SERIAL: Mutex<()> = Mutex::new(());

/// Holds the other end-to-end tests of this binary off until dropped.
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A running daemon with its own prefix and directory (removed on drop).
pub struct Daemon {
    child: Option<Child>,
    /// The service-name prefix.
    pub prefix: String,
    /// The test's temporary directory (config, logs, recorder dumps).
    pub dir: PathBuf,
}

/// A name unique to this process and moment.
pub fn unique(name: &str) -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    format!("{name}-{}-{nanos}", std::process::id())
}

/// A config file with the test's prefix and recorder directory, then `daemon_extra` in the
/// `[daemon]` table and `sections` after it.
pub fn write_config(
    dir: &std::path::Path,
    prefix: &str,
    daemon_extra: &str,
    sections: &str,
) -> PathBuf {
    let file = dir.join("uprightd.toml");
    // The tests share two cores with each other: a loop thread or the simulator may be kept
    // off the CPU for a few ms. The watchdog's stale and overrun limits are widened to what
    // such a machine can keep (each fault test still makes its fault for certain).
    let text = format!(
        "[daemon]\nrobot = \"wolfgang\"\nprefix = \"{prefix}\"\n{daemon_extra}\n[recorder]\ndir = \"recorder\"\n[watchdog]\nstale_ms = 100\noverrun_streak = 100\n{sections}\n"
    );
    std::fs::write(&file, text).expect("write config");
    file
}

/// A fresh prefix and temporary directory for test `name` (the directory is created).
pub fn place(name: &str) -> (String, PathBuf) {
    let id = unique(name);
    let dir = std::env::temp_dir().join(format!("uprightd-test-{id}"));
    std::fs::create_dir_all(&dir).expect("temp dir");
    (format!("upright-test/{id}/"), dir)
}

impl Daemon {
    /// Starts a daemon on a fresh [`place`] and waits until it answers.
    pub fn start(name: &str, daemon_extra: &str, sections: &str) -> Daemon {
        let (prefix, dir) = place(name);
        Daemon::start_in(prefix, dir, daemon_extra, sections)
    }

    /// Starts a daemon on `prefix` with its files in `dir` and waits until it answers.
    pub fn start_in(prefix: String, dir: PathBuf, daemon_extra: &str, sections: &str) -> Daemon {
        let config = write_config(&dir, &prefix, daemon_extra, sections);
        let child = Command::new(UPRIGHTD)
            .arg("--config")
            .arg(&config)
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(dir.join("stderr.log")).expect("log file"))
            .spawn()
            .expect("start uprightd");
        let d = Daemon {
            child: Some(child),
            prefix,
            dir,
        };
        d.wait_for("the daemon to answer", 20.0, |_| true);
        d
    }

    pub fn ctl(&self, args: &[&str]) -> Output {
        Command::new(UPRIGHTCTL)
            .arg("--prefix")
            .arg(&self.prefix)
            .args(args)
            .output()
            .expect("run uprightctl")
    }

    pub fn status(&self) -> Option<Value> {
        let out = self.ctl(&["status", "--json"]);
        if !out.status.success() {
            return None;
        }
        serde_json::from_slice(&out.stdout).ok()
    }

    /// Polls the status until `pred` holds; panics with the last status and the log if not.
    pub fn wait_for(&self, what: &str, timeout_s: f64, pred: impl Fn(&Value) -> bool) -> Value {
        let end = Instant::now() + Duration::from_secs_f64(timeout_s);
        let mut last = None;
        while Instant::now() < end {
            if let Some(s) = self.status() {
                if pred(&s) {
                    return s;
                }
                last = Some(s);
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        panic!(
            "timed out after {timeout_s} s waiting for {what}; last status {last:?}\nlog:\n{}",
            self.log()
        );
    }

    pub fn log(&self) -> String {
        std::fs::read_to_string(self.dir.join("stderr.log")).unwrap_or_default()
    }

    pub fn signal(&self, sig: &str) {
        let pid = self.child.as_ref().expect("running").id().to_string();
        let ok = Command::new("kill")
            .args([sig, &pid])
            .status()
            .expect("kill")
            .success();
        assert!(ok, "kill {sig} {pid}");
    }

    /// Waits for the daemon to exit; returns its exit code.
    pub fn wait_exit(&mut self, timeout_s: f64) -> Option<i32> {
        let child = self.child.as_mut().expect("running");
        let code = wait_child(child, timeout_s)?;
        self.child = None;
        code
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Waits up to `timeout_s` for `child` to exit: `Some(exit code)` once it has (the code is
/// `None` for a signal), `None` on timeout.
fn wait_child(child: &mut Child, timeout_s: f64) -> Option<Option<i32>> {
    let end = Instant::now() + Duration::from_secs_f64(timeout_s);
    while Instant::now() < end {
        if let Ok(Some(status)) = child.try_wait() {
            return Some(status.code());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    None
}

/// The status's state name.
pub fn state(s: &Value) -> &str {
    s["state"].as_str().unwrap_or("")
}

/// The status's latched fault names.
pub fn faults(s: &Value) -> Vec<String> {
    s["faults"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// The `upright` binary (for `upright virtual-robot`).
pub const UPRIGHT: &str = env!("CARGO_BIN_EXE_upright");

/// An `upright virtual-robot` process, logging to a file; killed on drop.
pub struct VirtualRobot {
    child: Option<Child>,
    log: PathBuf,
}

impl VirtualRobot {
    /// Starts `upright virtual-robot` with `args`, logging to `dir/virtual-robot.log`, and
    /// waits until it says that it serves its bus.
    pub fn start(dir: &std::path::Path, args: &[&str]) -> VirtualRobot {
        let log = dir.join("virtual-robot.log");
        let child = Command::new(UPRIGHT)
            .arg("virtual-robot")
            .args(args)
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).expect("log file"))
            .spawn()
            .expect("start upright virtual-robot");
        let mut robot = VirtualRobot {
            child: Some(child),
            log,
        };
        let end = Instant::now() + Duration::from_secs(20);
        while !robot.log().contains("upright: virtual robot") {
            if let Some(status) = robot
                .child
                .as_mut()
                .and_then(|c| c.try_wait().ok().flatten())
            {
                panic!("virtual robot exited with {status}:\n{}", robot.log());
            }
            assert!(
                Instant::now() < end,
                "virtual robot not ready:\n{}",
                robot.log()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        robot
    }

    /// What it wrote to stderr so far.
    pub fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// SIGTERM, then waits up to `timeout_s` for the exit; returns the exit code.
    pub fn terminate(&mut self, timeout_s: f64) -> Option<i32> {
        let child = self.child.as_mut()?;
        let pid = child.id().to_string();
        let _ = Command::new("kill").args(["-TERM", &pid]).status();
        let code = wait_child(child, timeout_s)?;
        self.child = None;
        code
    }
}

impl Drop for VirtualRobot {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}
