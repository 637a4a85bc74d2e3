//! The human summary of a computed branch that `continue` prints to stderr, and the one
//! step that writes a branch and prints it.

use anyhow::Result;
use continuation::Branch;

use crate::numbers::fixed;
use crate::output::Destination;

/// Writes `branch` to `destination` ([`crate::branch_file::write`]) and prints its
/// summary to stderr.
pub fn write_and_summarise(branch: &Branch, destination: &Destination) -> Result<()> {
    crate::branch_file::write(branch, destination)?;
    eprint!("{}", summary(branch, destination));
    Ok(())
}

/// Largest state printed in full at a special point; a larger one (a discretised PDE) is
/// summarised by the point's derived quantities and its size.
const PRINTED_STATE: usize = 12;

/// A short human summary of a branch: size, stop reason, special points.
pub fn summary(branch: &Branch, destination: &Destination) -> String {
    let mut text = format!(
        "{}: {} points in {}, {} special points -> {}\nstopped: {}\n",
        branch.problem,
        branch.points.len(),
        branch.continuation_parameter,
        branch.special_points.len(),
        destination.describe(),
        branch.termination.reason
    );
    for sp in &branch.special_points {
        let x: Vec<String> = if sp.x.len() <= PRINTED_STATE {
            branch
                .variables
                .iter()
                .zip(&sp.x)
                .map(|(v, x)| format!("{v}={}", fixed(*x, 6)))
                .collect()
        } else {
            sp.derived
                .0
                .iter()
                .map(|(name, value)| format!("{name}={}", fixed(*value, 6)))
                .chain([format!("(state of {} components in the file)", sp.x.len())])
                .collect()
        };
        let parameters = match &sp.parameters {
            Some(both) => both
                .0
                .iter()
                .map(|(name, value)| format!("{name}={}", fixed(*value, 10)))
                .collect::<Vec<_>>()
                .join(" "),
            None => format!(
                "{}={}",
                branch.continuation_parameter,
                fixed(sp.parameter, 10)
            ),
        };
        let mut line = format!("  {:<5} {parameters} {}", sp.label, x.join(" "));
        if let Some(user) = &sp.user {
            line.push_str(&format!(" [{user}]"));
        }
        for (name, value) in &sp.normal_form.0 {
            line.push_str(&format!(" [normal form {name} = {value:.6e}]"));
        }
        if let Some(omega) = sp.frequency {
            line.push_str(&format!(" omega={}", fixed(omega, 6)));
        }
        line.push_str(&format!(" (residual {:.1e})\n", sp.residual));
        text.push_str(&line);
    }
    text
}
