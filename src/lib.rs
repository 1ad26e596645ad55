//! upright: stand-up motions for humanoid robots.
//!
//! Cartesian quintic-spline stand-up motions (Stelter et al., ICAR 2021), stabilized by PD
//! control on the trunk's fused pitch and roll, turned into joint goals by allocation-free
//! inverse kinematics. Layers, from the bottom: math ([`spline`], [`orientation`], [`pd`],
//! [`pose`]), robot ([`joints`], [`model`], [`kinematics`]), behaviour ([`motion`],
//! [`stabilizer`], [`engine`]); around them the simulator ([`sim`]) and the daemon
//! ([`daemon`], with its robot backends in [`io`] and its IPC contract in [`ipc`]).

pub mod daemon;
pub mod engine;
pub mod io;
pub mod ipc;
pub mod joints;
pub mod kinematics;
pub mod model;
pub mod motion;
pub mod orientation;
pub mod pd;
pub mod pose;
pub mod problems;
pub mod sim;
pub mod spline;
pub mod stabilizer;
