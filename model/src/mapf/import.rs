//! What `coati import movingai` (and the Python package's `import_movingai`) makes of a
//! MovingAI map and scenario file: which agents, each a (start, goal) pair of cells, and the
//! scenario's name and description. One definition, so both front ends import the same
//! scenario and say the same things about bad input; reading the files and writing the
//! scenario stay with the caller.

use super::{Cell, GridMap, check_agents, parse_scen};
use crate::input::InputError;
use crate::options::{OptionError, OptionNames};

/// The agents of an import and the scenario's name and description.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    pub name: String,
    pub description: String,
    pub pairs: Vec<(Cell, Cell)>,
}

/// Why an import was refused: a file's problems, or an option that does not fit the file.
#[derive(Clone, Debug, PartialEq)]
pub enum ImportError {
    Input(InputError),
    Option(OptionError),
}

impl ImportError {
    /// The message, with an option named as `names` says (a flag on the command line).
    pub fn describe(&self, names: OptionNames) -> String {
        match self {
            ImportError::Input(e) => e.to_string(),
            ImportError::Option(e) => e.describe(names),
        }
    }
}

/// The first `agents` agents (all when `None`) of the scenario file `scen_source` (its text
/// `scen_text`) on `map` (whose file is `map_source`), checked against the map. The name is
/// `name` or `<scenario file stem>-a<N>`.
pub fn movingai(
    map: &GridMap,
    map_source: &str,
    scen_text: &str,
    scen_source: &str,
    agents: Option<usize>,
    name: Option<String>,
) -> Result<Imported, ImportError> {
    let mut rows = parse_scen(scen_text, scen_source).map_err(ImportError::Input)?;
    let n = agents.unwrap_or(rows.len());
    if n == 0 || n > rows.len() {
        let message =
            format!("is {n}, but {scen_source} has {} agents; give a number from 1 to {}", rows.len(), rows.len());
        return Err(ImportError::Option(OptionError::new("agents", message)));
    }
    rows.truncate(n);
    check_agents(&rows, map, scen_source).map_err(ImportError::Input)?;
    let stem = std::path::Path::new(scen_source).file_stem().map(|s| s.to_string_lossy().into_owned());
    let name = name.unwrap_or_else(|| format!("{}-a{n}", stem.unwrap_or_default()));
    let description = format!(
        "The first {n} agents of {} on {}, imported by coati import movingai",
        file_name(scen_source),
        file_name(map_source)
    );
    Ok(Imported { name, description, pairs: rows.iter().map(|a| (a.start, a.goal)).collect() })
}

/// The last component of a path as written (the whole text when it has none).
pub fn file_name(source: &str) -> String {
    std::path::Path::new(source)
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| source.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAP: &str = include_str!("../../../scenarios/mapf/random-32-32-10.map");
    const SCEN: &str = include_str!("../../../scenarios/mapf/random-32-32-10-random-1.scen");

    #[test]
    fn the_first_agents_with_the_default_name_and_a_count_out_of_range() {
        let map = GridMap::parse(MAP, "m/random-32-32-10.map").unwrap().map;
        let i =
            movingai(&map, "m/random-32-32-10.map", SCEN, "m/random-32-32-10-random-1.scen", Some(3), None).unwrap();
        assert_eq!(i.name, "random-32-32-10-random-1-a3");
        assert_eq!(
            i.description,
            "The first 3 agents of random-32-32-10-random-1.scen on random-32-32-10.map, imported by coati import movingai"
        );
        assert_eq!(i.pairs.len(), 3);
        let e = movingai(&map, "m.map", SCEN, "s.scen", Some(0), Some("x".into())).unwrap_err();
        let total = parse_scen(SCEN, "s.scen").unwrap().len();
        let expected = format!("is 0, but s.scen has {total} agents; give a number from 1 to {total}");
        assert_eq!(e.describe(OptionNames::Flags), format!("--agents: {expected}"));
        assert_eq!(e.describe(OptionNames::Keys), format!("agents: {expected}"));
    }
}
