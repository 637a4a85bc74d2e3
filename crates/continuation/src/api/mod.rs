//! The engine's library API: runs set up by name, not by index.
//!
//! - [`Equilibria`]: a branch of equilibria of a problem in one parameter, or a family of
//!   them over a second parameter;
//! - [`FromPoint`]: from a special point of a branch by label, the fold or Hopf curve in a
//!   second parameter, the other branch at a branch point, the cycles of a Hopf point and
//!   the period-doubled cycles of a period-doubling point;
//! - [`Explore`]: every branch of a parameter range, isolas included;
//! - [`ForcedResponse`]: the periodic response of a forced problem in one parameter;
//! - [`ProblemInfoBuilder`] (from [`ProblemInfo::builder`](crate::ProblemInfo::builder)):
//!   the names and defaults of a problem written in Rust;
//! - accessors on [`Branch`](crate::Branch) by name: [`values`](crate::Branch::values),
//!   [`special_point`](crate::Branch::special_point),
//!   [`special_points_of`](crate::Branch::special_points_of),
//!   [`special_value`](crate::Branch::special_value).
//!
//! Every builder checks names and values when it runs and returns a
//! [`ContinuationError`](crate::ContinuationError) whose variant names the bad item.

#[macro_use]
mod options;
mod access;
mod equilibria;
mod explore;
mod forced;
mod from_point;
mod info;
mod names;
#[cfg(test)]
pub(crate) mod test_problems;

pub use equilibria::Equilibria;
pub use explore::Explore;
pub use forced::ForcedResponse;
pub use from_point::FromPoint;
pub use info::ProblemInfoBuilder;
