//! qcar's presentation layer: what a person reads. Figures drawn as SVG or PNG
//! ([`figure`]), text tables for terminals ([`table`]) and numbers written for people
//! ([`table::num`]), and the recipes that turn results into figures ([`recipes`]).
//!
//! It sits above the core and below the front ends: the study's report and the
//! command-line program draw their figures through it, so a figure looks the same
//! wherever it is made, and only the crates that draw pull in the plotting stack.

pub mod figure;
pub mod recipes;
pub mod table;
