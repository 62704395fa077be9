//! Ride analysis of a [`crate::Response`]: comfort to ISO 2631-1, road holding and
//! suspension working space.
//!
//! Every metric is a function of a response returning a serialisable result whose fields
//! carry their units in their docs.

pub mod iso2631;
