//! `coati import`: scenarios from other tools' files.

use super::Outcome;
use crate::cli::ImportMovingaiArgs;
use crate::files;
use anyhow::{Result, anyhow};
use coati_model::OptionNames;
use coati_model::mapf::import::Imported;
use coati_model::mapf::{Cell, GridMap};
use coati_model::options::GridRobots;
use coati_model::{GridSource, Scenario};
use std::path::{Path, PathBuf};

/// `coati import movingai MAP SCEN`: a grid scenario of the map with the first N agents of
/// the scenario file, written so that it reads back (it is read back before it is written).
pub fn movingai(args: &ImportMovingaiArgs) -> Result<Outcome> {
    let map_text = files::read_text(&args.map)?;
    let map = read_map(&args.map, &map_text)?;
    let scen_text = files::read_text(&args.scen)?;
    let (map_source, scen_source) = (args.map.display().to_string(), args.scen.display().to_string());
    let imported = coati_model::mapf::import::movingai(
        &map,
        &map_source,
        &scen_text,
        &scen_source,
        args.agents,
        args.name.clone(),
    )
    .map_err(|e| anyhow!(e.describe(OptionNames::Flags)))?;
    let grid = GridOpts { map: &args.map, map_text: &map_text, robots: args.robots };
    let Imported { name, description, pairs } = imported;
    write_grid_scenario(&grid, map, name, description, &pairs, args.output.as_deref())?;
    Ok(Outcome::Clean)
}

/// The grid of a scenario being written: its map file and how its robots are made.
pub struct GridOpts<'a> {
    pub map: &'a Path,
    pub map_text: &'a str,
    pub robots: GridRobots,
}

/// Writes the grid scenario of `map` with a robot per (start, goal) pair, `A0`, `A1`, … (to
/// standard output when `output` is `None`), naming the map relative to the scenario's
/// directory. The text is read back as any command would read it before it is written.
pub fn write_grid_scenario(
    g: &GridOpts<'_>,
    map: GridMap,
    name: String,
    description: String,
    pairs: &[(Cell, Cell)],
    output: Option<&Path>,
) -> Result<()> {
    let out_dir = output.and_then(Path::parent).map(Path::to_path_buf).unwrap_or_default();
    let map_path = relative_path(g.map, &out_dir)?;
    let grid = GridSource { path: map_path, cell: g.robots.cell, map, rects: 0 };
    let scenario = Scenario::on_grid(name, description, grid, g.robots.params(), g.robots.d_safe, pairs);
    let text = scenario.to_toml();
    let map_source = g.map.display().to_string();
    let maps = |_: &str| -> Result<(String, String), String> { Ok((map_source.clone(), g.map_text.to_string())) };
    let source = output.map_or("the scenario".to_string(), |p| p.display().to_string());
    let back = Scenario::parse_with(&text, &source, &maps).map_err(|e| anyhow!("{e}"))?;
    for w in &back.warnings {
        eprintln!("warning: {w}");
    }
    match output {
        Some(path) => {
            files::write_atomic(path, text.as_bytes())?;
            let grid = scenario.grid.as_ref().expect("a grid scenario");
            eprintln!(
                "scenario {} written to {} ({} robot{} on a {} x {} map, {} blocked cells as {} rectangles)",
                scenario.name,
                path.display(),
                scenario.robots.len(),
                if scenario.robots.len() == 1 { "" } else { "s" },
                grid.map.width,
                grid.map.height,
                grid.map.blocked_count(),
                grid.rects,
            );
        }
        None => print!("{text}"),
    }
    Ok(())
}

/// Reads a MovingAI map; its warnings go to standard error.
pub fn read_map(path: &Path, text: &str) -> Result<GridMap> {
    let parsed = GridMap::parse(text, &path.display().to_string()).map_err(|e| anyhow!("{e}"))?;
    for w in &parsed.warnings {
        eprintln!("warning: {w}");
    }
    Ok(parsed.map)
}

/// `target` as a path relative to the directory `base` (both may be relative to the current
/// directory; `base` empty is the current directory), with `/` between components.
pub fn relative_path(target: &Path, base: &Path) -> Result<String> {
    let absolute = |p: &Path| -> Result<PathBuf> {
        let p = if p.as_os_str().is_empty() { Path::new(".") } else { p };
        std::fs::canonicalize(p).map_err(|e| anyhow!("{}: {e}", p.display()))
    };
    let target = absolute(target)?;
    let base = absolute(base).map_err(|e| anyhow!("the output directory {e}; create it first"))?;
    let (t, b): (Vec<_>, Vec<_>) = (target.components().collect(), base.components().collect());
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut parts: Vec<String> = vec!["..".to_string(); b.len() - common];
    parts.extend(t[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    Ok(parts.join("/"))
}

#[cfg(test)]
mod tests {
    use super::relative_path;

    #[test]
    fn a_map_is_named_relative_to_the_scenario_directory() {
        let dir = std::env::temp_dir().join(format!("coati-rel-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("maps")).unwrap();
        std::fs::create_dir_all(dir.join("out/deep")).unwrap();
        std::fs::write(dir.join("maps/m.map"), "x").unwrap();
        assert_eq!(relative_path(&dir.join("maps/m.map"), &dir.join("out/deep")).unwrap(), "../../maps/m.map");
        assert_eq!(relative_path(&dir.join("maps/m.map"), &dir).unwrap(), "maps/m.map");
        let missing = relative_path(&dir.join("maps/m.map"), &dir.join("nope")).unwrap_err().to_string();
        assert!(missing.contains("create it first"), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
