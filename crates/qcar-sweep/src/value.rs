//! The value of a swept parameter: a number, a whole number (a seed) or a name.

use std::fmt;

/// Largest whole number a seed written as a float (or drawn from a sampled range) may
/// take: 2^53, below which every integer is exact in an `f64`.
pub const MAX_EXACT: u64 = qcar::road::iso8608::MAX_SEED;

/// A value of a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Value {
    /// A number in the parameter's SI unit.
    Num(f64),
    /// A whole number (a seed).
    Int(u64),
    /// A name (road type, class, shape, sweep law), from the parameter's list.
    Name(&'static str),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Num(v) => write!(f, "{v}"),
            Value::Int(v) => write!(f, "{v}"),
            Value::Name(n) => f.write_str(n),
        }
    }
}

impl From<Value> for qcar::error::Value {
    fn from(v: Value) -> Self {
        match v {
            Value::Int(i) => qcar::error::Value::Integer(i.into()),
            // As the parameter's own display writes them, in messages too.
            other => qcar::error::Value::Text(other.to_string()),
        }
    }
}
