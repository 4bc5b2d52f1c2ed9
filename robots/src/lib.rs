#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod acm;
pub mod chain;
pub mod config;
pub mod errors;
pub mod fk;
pub mod ik;
pub mod irm;
pub mod model;
mod names;
pub mod robot;
pub mod solid;
pub mod spheres;
pub mod urdf;

pub use chain::Chain;
pub use errors::{Result, RobotError};
pub use fk::{fk_configurations, joint_positions, pose_array, poses_by_link};
pub use ik::{IkOptions, IkSolution, IkSolver};
pub use model::{Joint, JointKind, Link, RobotModel, Shape};
pub use robot::{Group, Robot, Variable, shipped_irm};
pub use urdf::{MissingMesh, UrdfOptions, load_urdf, parse_urdf};
