//! `coati import`: scenarios from other tools' files.

use super::Outcome;
use crate::cli::{ImportLorrArgs, ImportMovingaiArgs};
use crate::files;
use anyhow::{Result, anyhow, bail};
use coati_model::OptionNames;
use coati_model::lorr::{self, Goals, ImportSources, LorrInfo, LorrProblem};
use coati_model::mapf::import::{Imported, file_name};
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

/// `coati import lorr PROBLEM.json`: a grid scenario of the problem's map with the first N
/// robots of its agents file, each robot's goal from its first task or from where its path
/// ends in an output of the problem; the scenario keeps the problem's timing and delays.
pub fn lorr(args: &ImportLorrArgs) -> Result<Outcome> {
    let goals = match args.goals.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["first-task"] => None,
        ["from-output", output] => Some(PathBuf::from(output)),
        ["from-output"] => bail!("--goals from-output: name the output file (--goals from-output OUTPUT.json)"),
        other => bail!("--goals {}: use `first-task` or `from-output OUTPUT.json`", other.join(" ")),
    };
    let problem_source = args.problem.display().to_string();
    let problem = LorrProblem::parse(&files::read_text(&args.problem)?, &problem_source).map_err(|e| anyhow!("{e}"))?;
    let dir = args.problem.parent().map(Path::to_path_buf).unwrap_or_default();
    let map_path = dir.join(&problem.map_file);
    let agents_path = dir.join(&problem.agent_file);
    let map_text = files::read_text(&map_path)?;
    let map = read_map(&map_path, &map_text)?;
    let agents_text = files::read_text(&agents_path)?;
    let (agents_source, map_name) = (agents_path.display().to_string(), file_name(&map_path.to_string_lossy()));
    let sources = ImportSources {
        problem: &problem,
        problem_name: &file_name(&args.problem.to_string_lossy()),
        map: &map,
        map_name: &map_name,
        agents_text: &agents_text,
        agents_source: &agents_source,
    };
    let (text, source) = match &goals {
        None => {
            let tasks_path = dir.join(&problem.task_file);
            (files::read_text(&tasks_path)?, tasks_path.display().to_string())
        }
        Some(output) => (files::read_text(output)?, output.display().to_string()),
    };
    let goals = match goals {
        None => Goals::FirstTask { text: &text, source: &source },
        Some(_) => Goals::FromOutput { text: &text, source: &source },
    };
    let imported = lorr::import(&sources, args.agents, goals).map_err(|e| anyhow!("{e}"))?;
    for w in &imported.warnings {
        eprintln!("warning: {w}");
    }
    let name = args.name.clone().unwrap_or(imported.name);
    let grid = GridOpts { map: &map_path, map_text: &map_text, robots: args.robots };
    write_scenario(
        &grid,
        map,
        (name, imported.description),
        &imported.pairs,
        Some(imported.info),
        args.output.as_deref(),
    )?;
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
    write_scenario(g, map, (name, description), pairs, None, output)
}

/// [`write_grid_scenario`], with what the scenario keeps of a LoRR problem.
fn write_scenario(
    g: &GridOpts<'_>,
    map: GridMap,
    (name, description): (String, String),
    pairs: &[(Cell, Cell)],
    lorr: Option<LorrInfo>,
    output: Option<&Path>,
) -> Result<()> {
    let out_dir = output.and_then(Path::parent).map(Path::to_path_buf).unwrap_or_default();
    let map_path = relative_path(g.map, &out_dir)?;
    let grid = GridSource { path: map_path, cell: g.robots.cell, map, rects: 0 };
    let mut scenario = Scenario::on_grid(name, description, grid, g.robots.params(), g.robots.d_safe, pairs);
    scenario.lorr = lorr;
    let text = scenario.to_toml();
    let map_source = g.map.display().to_string();
    let maps = |_: &str| -> Result<(String, String), String> { Ok((map_source.clone(), g.map_text.to_string())) };
    let source = output.map_or("the scenario".to_string(), |p| p.display().to_string());
    let back = Scenario::parse_with(&text, &source, &maps).map_err(|e| anyhow!("{e}"))?;
    // The map's own warnings were said when it was read (`read_map`); the read-back finds
    // them again and says only what is new.
    let said = GridMap::parse(g.map_text, &map_source).map(|p| p.warnings).unwrap_or_default();
    for w in back.warnings.iter().filter(|w| !said.contains(w)) {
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
