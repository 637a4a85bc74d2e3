//! `bifurcar continue PROBLEM --param P --family NAME=VALUES`: one branch per value of a
//! second parameter, traced in parallel, one branch file per value.

use std::path::Path;

use anyhow::{bail, Context, Result};
use continuation::{continue_family, DynProblem};

use super::continue_cmd::{write_branch, Args};

/// The values of `--family NAME=...`.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    /// The parameter that differs between the members.
    pub name: String,
    /// Its values, in the order the branches are reported.
    pub values: Vec<f64>,
}

/// Parses `NAME=V1,V2,...` or `NAME=FROM:TO:COUNT` (`COUNT >= 2` equally spaced values
/// from `FROM` to `TO`, each rounded to 15 significant digits so that `0.1:0.5:5` gives
/// exactly the decimals 0.1, 0.2, 0.3, 0.4, 0.5). Used as a clap value parser.
pub fn parse_family(text: &str) -> Result<Family, String> {
    let (name, list) = text.split_once('=').ok_or_else(|| {
        format!("'{text}' is not of the form NAME=V1,V2,... or NAME=FROM:TO:COUNT")
    })?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("'{text}' has no parameter name before '='"));
    }
    let number = |s: &str| -> Result<f64, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("'{}' in '{text}' is not a number", s.trim()))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{name} = {v} in '{text}' is not a finite number"))
        }
    };
    let values = if list.contains(':') {
        let parts: Vec<&str> = list.split(':').collect();
        let [from, to, count] = parts[..] else {
            return Err(format!(
                "range '{list}' in '{text}' is not of the form FROM:TO:COUNT"
            ));
        };
        let (from, to) = (number(from)?, number(to)?);
        let count: usize = count
            .trim()
            .parse()
            .ok()
            .filter(|&c| c >= 2)
            .ok_or_else(|| {
                format!(
                    "count '{}' in '{text}' must be an integer of at least 2",
                    count.trim()
                )
            })?;
        (0..count)
            .map(|i| {
                let v = from + (to - from) * i as f64 / (count - 1) as f64;
                format!("{v:.14e}")
                    .parse()
                    .expect("a formatted number parses")
            })
            .collect()
    } else {
        list.split(',')
            .map(number)
            .collect::<Result<Vec<f64>, String>>()?
    };
    for (i, v) in values.iter().enumerate() {
        if values[..i].contains(v) {
            return Err(format!("{name} = {v} is listed twice in '{text}'"));
        }
    }
    Ok(Family {
        name: name.to_owned(),
        values,
    })
}

/// Traces the family asked for by `args.family` (the other options as for one branch),
/// writes `<out-dir>/<problem>-<param>-<name>=<value>.json` per member and prints the
/// members' summaries in the order of the values. A member that fails is reported with its
/// value and does not stop the others; the command then fails after writing the rest.
pub fn run(
    args: &Args,
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    start: &[f64],
) -> Result<()> {
    let family = args.family.as_ref().expect("run is called with --family");
    let info = problem.info();
    let member = crate::assign::parameter_index(info, &family.name)
        .with_context(|| format!("--family {}", family.name))?;
    if member == free {
        bail!(
            "--family {}: the family parameter must differ from the continuation parameter --param {}",
            family.name,
            args.param
        );
    }
    if args.sets.iter().any(|(name, _)| *name == family.name) {
        bail!(
            "--family {0} and --set {0}=... both give {0}; use one of them",
            family.name
        );
    }
    let results = continue_family(
        problem,
        params,
        free,
        member,
        &family.values,
        start,
        &args.settings(),
    )?;
    let dir = Path::new(args.out_dir.as_deref().unwrap_or("output"));
    let mut failed = Vec::new();
    for (value, result) in family.values.iter().zip(results) {
        let member = format!("{}={value}", family.name);
        let written = result
            .with_context(|| {
                format!(
                    "cannot start the continuation of '{}' in {}",
                    info.name, args.param
                )
            })
            .and_then(|branch| {
                let file = dir.join(format!("{}-{}-{member}.json", info.name, args.param));
                write_branch(&branch, &file.to_string_lossy())
            });
        if let Err(e) = written {
            eprintln!("{member}: error: {e:#}");
            failed.push(member);
        }
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} family members failed: {}",
            failed.len(),
            family.values.len(),
            failed.join(", ")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_ranges_parse_and_bad_ones_are_explained() {
        let f = parse_family("k=0.1, 0.2,0.4").unwrap();
        assert_eq!((f.name.as_str(), f.values), ("k", vec![0.1, 0.2, 0.4]));
        let f = parse_family("k=0.1:0.5:5").unwrap();
        assert_eq!(f.values, vec![0.1, 0.2, 0.3, 0.4, 0.5]);
        let f = parse_family("mu=1:-1:3").unwrap();
        assert_eq!(f.values, vec![1.0, 0.0, -1.0]);
        for (text, message) in [
            ("k", "NAME=V1"),
            ("=1,2", "no parameter name"),
            ("k=0.1,x", "'x' in 'k=0.1,x' is not a number"),
            ("k=0.1,inf", "not a finite number"),
            ("k=0:1", "FROM:TO:COUNT"),
            ("k=0:1:1", "at least 2"),
            ("k=0:1:2.5", "at least 2"),
            ("k=0.1,0.2,0.1", "listed twice"),
        ] {
            let err = parse_family(text).unwrap_err();
            assert!(err.contains(message), "{text}: {err}");
        }
    }
}
