//! stsc: a sit-to-stand motion compiler for the NAO humanoid.
//!
//! Given a chair and a robot description, [`compile()`] plans how NAO rises
//! from the seat (or sits down on it) as Gongor, Tutsoy and Colak (2017)
//! describe, checks the plan, and returns a [`timeline::Timeline`] that the
//! back ends write as Choregraphe and NAOqi files. The pipeline, and where
//! each part lives:
//!
//! 1. **Data in.** The robot ([`robot`]: links, masses, limits, the shells
//!    of its body, the planner's settings; NAO V5 and V6 built in) and the
//!    chair ([`chair`]: height and its tolerance, stool or box), both
//!    validated into a [`CompileRequest`] before anything runs ([`cli`]
//!    turns the command line into one).
//! 2. **The stages** ([`stages`], pure functions in the paper's order):
//!    the seated pose the chair implies (Eq. 3), the pose made ready to rise,
//!    the CoM estimate relative to the feet (Eq. 1), the hip and ankle
//!    updates that bring it over the support polygon (Eqs. 4-8), the phase
//!    plan, the cubic trajectories (Eq. 9) and their sampling into Bezier
//!    keys.
//! 3. **The search** ([`search`]): the planner's free choices (where NAO
//!    sits, where the CoM goes before seat-off) picked for the largest
//!    worst-case margin over the uncertainty of a real chair and robot.
//! 4. **The check** ([`stability`]): every 10 ms of any timeline, forward
//!    kinematics and inverse dynamics of the whole body, the exact ZMP and
//!    the CoP against the support of seat and feet, joint limits, motor
//!    torques, rolling feet, and the shells' clearance to chair and floor
//!    ([`clearance`]); a verdict with the rule, time and value that decided
//!    it.
//! 5. **Out** ([`emit`], one module per format): Choregraphe's Python
//!    export, `.xar` timelines, project folders and box libraries, Webots
//!    motions, JSON; written atomically by [`io`], floats formatted in one
//!    place ([`number`]).
//!
//! Beside the pipeline: [`read`] turns existing motion files into the same
//! timeline (so they can be checked, converted and simulated), [`sweep`]
//! compiles over many chair heights, [`simulate`] plays a timeline on a
//! rigid-body NAO on a rigid chair, [`trials`] repeats that over robots and
//! chairs drawn from an uncertainty model, and [`plot`] draws all of it.
//! `docs/algorithm.md` explains each equation's translation into code.
//!
//! # Layers
//!
//! Every module sits in one layer and uses (`crate::` paths, `super::`,
//! its own submodules) only modules of its own layer and the layers below;
//! within a layer, modules do not depend on each other in a circle.
//! `tests/layers.rs` reads this table and every file of `src/` and fails on
//! an import from a higher layer, on such a circle, and on a module the
//! table does not place (a new module is placed here, deliberately). Tests
//! (`#[cfg(test)]`) and comments may refer to anything.
//! `docs/architecture.md` draws the same picture for a newcomer.
//!
//! | Layer | What | Modules |
//! |---|---|---|
//! | 1 | numbers and errors | `number`, `error` |
//! | 2 | io, JSON text and the timeline IR | `io`, `json`, `timeline` |
//! | 3 | robot, chair and pose data | `robot`, `chair`, `pose` |
//! | 4 | kinematics, dynamics, robot descriptions | `robot::kinematics`, `robot::dynamics`, `robot::description` |
//! | 5 | the stages, clearance, the check, the runtime controller | `stages`, `clearance`, `stability`, `controller` (to come) |
//! | 6 | compile: the pipeline | `compile` |
//! | 7 | the search: the planner | `search` |
//! | 8 | simulate and trials | `simulate`, `trials` |
//! | 9 | sweep | `sweep` |
//! | 10 | readers and writers | `read`, `emit`, `schema` |
//! | 11 | plot | `plot` |
//! | 12 | the command line | `cli` |
//!
//! A module's submodules are in its layer unless the table names them
//! (`robot::uncertainty` is robot data; `robot::kinematics` is a layer up).
//! The crate root (this file's re-exports) and the binary (`main.rs`) sit
//! above every layer.
pub mod chair;
pub mod clearance;
pub mod cli;
pub mod compile;
pub mod controller;
pub mod emit;
pub mod error;
pub mod io;
pub mod json;
pub mod number;
pub mod plot;
pub mod pose;
pub mod read;
pub mod robot;
pub mod schema;
pub mod search;
pub mod simulate;
pub mod stability;
pub mod stages;
pub mod sweep;
pub mod timeline;
pub mod trials;

pub use error::Error;

pub use compile::{CompileRequest, Compiled};
pub use search::compile;
