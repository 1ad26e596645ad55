//! The real-time tick allocates nothing: a counting global allocator watches 10,000 ticks of
//! every motion of every robot (stabilizer, IK, planning at motion start included).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{UnitQuaternion, Vector3};
use upright::engine::{Command, Engine, State};
use upright::motion::Motion;

struct Counting;

thread_local! {
    /// Counting is per thread: the test harness's own threads may allocate meanwhile.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn tick_allocates_nothing() {
    const TICKS: u64 = 10_000;
    for robot in common::ROBOTS {
        let (model, motions) = common::load(robot);
        for motion in Motion::ALL {
            let mut engine = Engine::new(&model, motions.params());
            let joints = engine.stance_joints();
            let trunk = common::lying_orientation(motion);
            let command = match motion {
                Motion::Rise => Command::Rise,
                Motion::Descend => Command::SitDown,
                Motion::Walkready => Command::Walkready,
                m => Command::StandUp(common::direction(m)),
            };
            // Warm up outside the count (first tick, nothing else is lazily allocated).
            engine.tick(&common::input(&model, 0, joints, trunk));
            let mut wobble = 0u64;
            ALLOCATIONS.store(0, Ordering::Relaxed);
            COUNTING.with(|c| c.set(true));
            engine.command(command).unwrap();
            let mut restarts = 0;
            for i in 1..=TICKS {
                // A slightly moving trunk keeps the stabilizer busy.
                wobble = wobble.wrapping_mul(6364136223846793005).wrapping_add(1);
                let tilt = ((wobble >> 40) as f64 / (1u64 << 24) as f64 - 0.5) * 0.1;
                let imu = trunk * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt);
                let out = *engine.tick(&common::input(&model, i * 2_000_000, joints, imu));
                if !matches!(out.state, State::StandingUp | State::SittingDown) {
                    // Motion over: start it again (planning happens inside the next tick).
                    engine.command(Command::Hold).unwrap();
                    engine.tick(&common::input(&model, i * 2_000_000 + 1, joints, imu));
                    engine.command(command).unwrap();
                    restarts += 1;
                }
            }
            COUNTING.with(|c| c.set(false));
            let n = ALLOCATIONS.load(Ordering::Relaxed);
            assert_eq!(n, 0, "{robot} {motion:?}: {n} allocations in {TICKS} ticks");
            assert!(restarts > 0, "{robot} {motion:?}: motion never completed");
        }
    }
}
