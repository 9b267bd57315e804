//! `fonav suite`: generated scenario suites. `generate` writes seeded scenarios as ordinary
//! scenario TOML files; [`load`] gives the scenarios of a built-in suite or a directory of files
//! to `fonav eval --suite`.

use crate::error::CliError;
use fonav_sim::Scenario;
use fonav_sim::suite::{self, BUILTIN_SUITES};
use std::path::{Path, PathBuf};

/// `fonav suite` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum SuiteCommand {
    /// Write seeded, procedurally generated scenarios (crossings, head-on, overtaking, groups,
    /// standing and emerging people, people from behind, robots meeting, crowds) as TOML files;
    /// every one is checked solvable (a robot that waits long enough can pass).
    Generate(GenerateArgs),
    /// List the built-in suites.
    List,
}

/// Arguments of `fonav suite generate`.
#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    /// The map the scenarios run on.
    #[arg(long, value_parser = ["warehouse", "hospital"], default_value = "warehouse")]
    pub map: String,
    /// Number of scenarios (families are cycled evenly).
    #[arg(long, default_value_t = 50)]
    pub count: usize,
    /// Seed: the same seed writes the same files.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory (created; existing files of the same names are replaced).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs a `fonav suite` subcommand.
pub fn run(cmd: &SuiteCommand) -> Result<(), CliError> {
    match cmd {
        SuiteCommand::Generate(a) => {
            if a.count == 0 {
                return Err(CliError::Usage("--count must be at least 1".into()));
            }
            let files = suite::generate(&a.map, a.count, a.seed)?;
            let scenarios = files
                .into_iter()
                .map(|f| Scenario::from_file(&format!("generated {}", f.name), f))
                .collect::<Result<Vec<_>, _>>()?;
            let written = write_scenarios(&a.out, &scenarios)?;
            say!(
                "{} scenarios on {} (seed {}) in {}",
                written.len(),
                a.map,
                a.seed,
                a.out.display()
            );
            for (family, n) in family_counts(&scenarios) {
                say!("  {family:<16} {n}");
            }
            Ok(())
        }
        SuiteCommand::List => {
            for (name, map, count, seed) in BUILTIN_SUITES {
                say!("{name:<16} {count} scenarios on {map}, seed {seed}");
            }
            Ok(())
        }
    }
}

/// Writes each scenario as `<dir>/<name>.toml`; returns the paths.
pub(crate) fn write_scenarios(
    dir: &Path,
    scenarios: &[Scenario],
) -> Result<Vec<PathBuf>, CliError> {
    std::fs::create_dir_all(dir).map_err(CliError::io(format!("creating {}", dir.display())))?;
    scenarios
        .iter()
        .map(|s| {
            let path = dir.join(format!("{}.toml", s.file.name));
            std::fs::write(&path, s.to_toml())
                .map_err(CliError::io(format!("writing {}", path.display())))?;
            Ok(path)
        })
        .collect()
}

/// The family of a scenario (`other` for a file without one).
pub(crate) fn family(s: &Scenario) -> &str {
    s.file.family.as_deref().unwrap_or("other")
}

/// How many scenarios each family has, in family order of first appearance.
fn family_counts(scenarios: &[Scenario]) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::new();
    for s in scenarios {
        match out.iter_mut().find(|(f, _)| f == family(s)) {
            Some((_, n)) => *n += 1,
            None => out.push((family(s).to_string(), 1)),
        }
    }
    out
}

/// The scenarios of a built-in suite (generated now) or of every `*.toml` in a directory
/// (sorted by file name).
pub(crate) fn load(name_or_dir: &str) -> Result<Vec<Scenario>, CliError> {
    if let Some(files) = suite::builtin_suite(name_or_dir) {
        return files?
            .into_iter()
            .map(|f| {
                Ok(Scenario::from_file(
                    &format!("{name_or_dir}/{}", f.name),
                    f,
                )?)
            })
            .collect();
    }
    let dir = Path::new(name_or_dir);
    if !dir.is_dir() {
        let known: Vec<&str> = BUILTIN_SUITES.iter().map(|s| s.0).collect();
        return Err(CliError::Usage(format!(
            "--suite {name_or_dir}: neither a built-in suite ({}) nor a directory",
            known.join(", ")
        )));
    }
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(CliError::io(format!("reading {}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(CliError::Usage(format!(
            "--suite {name_or_dir}: the directory has no .toml scenario files"
        )));
    }
    paths
        .iter()
        .map(|p| Ok(Scenario::load(&p.display().to_string())?))
        .collect()
}
