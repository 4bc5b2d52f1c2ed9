#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod e2e;
pub mod render;
pub mod view;
