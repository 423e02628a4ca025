//! Emitters: what the pipeline's results look like to people and other tools.

pub mod axis;
pub mod build;
pub mod fleet;
pub mod inspect;
pub mod monitor_code;
pub mod plot;
pub mod report;
pub mod split;
pub mod summary;
pub mod timeline;
