//! Model files: systems of ODEs `x' = f(x, p)` (or forced systems `x' = f(x, t, p)`) written as text equations in a TOML file,
//! compiled once and evaluated generically over the engine's [`Scalar`] types, so that
//! Jacobians and the higher derivatives for normal forms are exact (forward-mode automatic
//! differentiation), never finite differences.
//!
//! # The file
//! ```toml
//! name = "duffing-slow-flow"          # optional; default: the file name without .toml
//! description = "..."                # optional
//! variables = ["p", "q"]              # state variables, in order
//! [parameters]                        # name = value, in order (finite numbers)
//! sigma = -1.0
//! mu = 0.1
//! [equations]                         # one per variable: p' = ..., q' = ...
//! p = "-mu*p - sigma*q"
//! q = "-mu*q + sigma*p"
//! [derived]                           # optional output quantities
//! a = "sqrt(p^2 + q^2)"
//! [events]                            # optional: zeros located as UZ points
//! a_is_one = "p^2 + q^2 - 1"
//! [forcing]                           # optional: a forced system x' = f(x, t, p)
//! period = "2*pi/sigma"               # its period, an expression of the parameters
//! [start]                             # optional initial state (missing ones are 0)
//! p = 0.0
//! ```
//!
//! # Indexed variables
//! A discretised PDE declares families of variables over integer ranges instead of
//! listing its unknowns:
//! ```toml
//! variables = ["u[1..n]"]             # also "(u, v)[1..n]" (interleaved), "u[1..n, 1..m]"
//! [sizes]                             # integers; ModelProblem::parse_sized overrides them
//! n = 100
//! [constants]                         # numbers or expressions of sizes, earlier constants
//! h = "1/(n+1)"
//! [equations]                         # "u[i]" for every element, "u[1]" for one row
//! "u[i]" = "u[i-1] - 2*u[i] + u[i+1] + h^2*lambda*exp(u[i])"
//! [boundary]                          # values of the elements outside the ranges
//! "u[0]" = 0
//! "u[n+1]" = 0
//! ```
//! Elements are ordered row-major (the last index runs fastest), interleaved families
//! element by element; an element is named `u[3]` (`u[2,5]`). Indices are integer
//! expressions of numbers, sizes, constants and the key's index names. Of the keys of
//! `[equations]`, `[boundary]` and `[start]` that match an element, the one with the most
//! fixed indices applies (as many is an error). A boundary value may read elements inside
//! the ranges only. Each equation is lexed once and instantiated per element into the one
//! program, in time linear in the number of unknowns (at most [`MAX_UNKNOWNS`]).
//!
//! # The expression language
//! - Numbers: `1`, `1.5`, `.5`, `2.`, `1e-3`, `1.5E+2` (no sign: `-1` is unary minus).
//! - Names: a letter or `_`, then letters, digits or `_`: the variables, the parameters,
//!   and the constants `pi` and `e`; in the equations of a model with `[forcing]` also the
//!   time `t` (which is then no other name). Derived quantities and events can use the
//!   same names but `t` (not each other).
//! - Operators, loosest first: `+ -` (left-associative), `* /` (left-associative), unary
//!   `-` and `+`, then `^` (right-associative). So `-x^2 = -(x^2)`, `2^3^2 = 2^9`,
//!   `a/b*c = (a/b)*c`, and `2^-1` is allowed. Products need `*` (`2x` is an error).
//! - Functions: `sin cos tan exp ln log sqrt abs sinh cosh tanh atan` (one argument),
//!   `atan2(y, x) pow(x, y) min(a, b) max(a, b)`. **`log` is the natural logarithm**, the
//!   same as `ln`.
//! - Powers: `x^n` with an integer constant `n` (|n| <= 64) is computed by repeated
//!   multiplication (exact derivatives at `x = 0` too, negative `x` allowed); a non-integer
//!   constant exponent uses `powf`; a non-constant exponent `x^y` is `exp(y ln x)`, defined
//!   for `x > 0` only. `pow(x, y)` is the same as `x^y`.
//! - Non-smooth functions differentiate by the branch taken at the point: `abs(x)` has
//!   derivative `+1` for `x >= 0` and `-1` for `x < 0`; `min(a, b)` and `max(a, b)` return
//!   the argument selected by value with all of its derivatives, the first one on a tie.
//! - Whitespace (including newlines) is free. Errors give the line and column in the file.
//!
//! Compilation folds constants and stores identical sub-expressions once (across all
//! equations), producing a flat register program ([`Program`]) that evaluates without
//! allocating.

#![warn(missing_docs)]

mod expr;
mod file;
mod indexed;
mod lexer;
mod program;

pub use expr::{
    compile, is_identifier, is_reserved, line_column, Builder, ExprError, CONSTANTS, FUNCTIONS,
    MAX_DEPTH,
};
pub use file::{ErrorKind, ModelError, ModelProblem};
pub use indexed::MAX_UNKNOWNS;
pub use program::{Func1, Func2, Op, Program};

pub use continuation::Scalar;

#[cfg(test)]
mod tests;
