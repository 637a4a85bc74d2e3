//! Model files: systems of ODEs written as text equations.
