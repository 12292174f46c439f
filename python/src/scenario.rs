//! `coati.Scenario`: a scenario read from its file (`load_scenario`) or imported from a
//! MovingAI map and scenario file (`import_movingai`), as `coati import movingai` makes it.
//!
//! A grid scenario keeps where its map file is, so that `write(path)` names the map relative
//! to the new file's directory, as the command line's `-o` does; the text is read back as
//! any command would read it before it is written.

use crate::{errors, files};
use coati_model::mapf::GridMap;
use coati_model::mapf::import;
use coati_model::options::GridRobots;
use coati_model::{GridSource, OptionNames, Parsed, Scenario};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

/// A scenario: the world, the robots, the obstacles (format v1).
#[pyclass(name = "Scenario", module = "coati", frozen)]
pub struct PyScenario {
    pub scenario: Scenario,
    /// A grid scenario's map: its file (absolute) and text.
    map: Option<(PathBuf, String)>,
}

impl PyScenario {
    /// The scenario's TOML with its map named relative to `dir`.
    fn text_for(&self, dir: &Path) -> PyResult<String> {
        let mut scenario = self.scenario.clone();
        if let (Some(grid), Some((file, _))) = (scenario.grid.as_mut(), &self.map) {
            grid.path = files::relative_path(file, dir)?;
        }
        Ok(scenario.to_toml())
    }
}

#[pymethods]
impl PyScenario {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// The robots' ids, in scenario order (the order of every per-robot array).
    #[getter]
    fn robots(&self) -> Vec<String> {
        self.scenario.robots.iter().map(|r| r.id.clone()).collect()
    }

    /// The clearance every robot must keep beyond touching (`[safety] d_safe`), map units.
    #[getter]
    fn d_safe(&self) -> f64 {
        self.scenario.d_safe
    }

    /// Whether the scenario is on a MovingAI grid map.
    #[getter]
    fn is_grid(&self) -> bool {
        self.scenario.grid.is_some()
    }

    /// The scenario as TOML (format v1), its map named relative to the current directory.
    fn to_toml(&self) -> PyResult<String> {
        self.text_for(Path::new(""))
    }

    /// Writes the scenario to `path` (TOML, format v1), a grid scenario's map named relative
    /// to the file's directory. The text is read back before it is written; the file appears
    /// whole or not at all.
    fn write(&self, path: PathBuf) -> PyResult<()> {
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let text = self.text_for(&dir)?;
        let map = self.map.clone();
        let maps = move |_: &str| -> Result<(String, String), String> {
            map.clone().map(|(f, t)| (f.display().to_string(), t)).ok_or_else(|| "the scenario has no map".into())
        };
        Scenario::parse_with(&text, &path.display().to_string(), &maps).map_err(|e| errors::input(e.to_string()))?;
        files::write_atomic(&path, text.as_bytes())
    }

    fn __repr__(&self) -> String {
        let grid = self.scenario.grid.as_ref().map(|g| format!(", grid {} x {}", g.map.width, g.map.height));
        format!(
            "<coati.Scenario {:?}: {} robots{}>",
            self.scenario.name,
            self.scenario.robots.len(),
            grid.unwrap_or_default()
        )
    }
}

/// Warnings of a reader, as Python warnings (`UserWarning`).
fn warn(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let module = py.import("warnings")?;
    for w in warnings {
        module.call_method1("warn", (w.as_str(),))?;
    }
    Ok(())
}

/// Reads and checks the scenario file `path` (TOML, format v1), and a grid scenario's map
/// (named relative to the scenario's directory). Bad input raises `InputError` with the
/// command line's message; suspicious but valid content gives warnings.
#[pyfunction]
pub fn load_scenario(py: Python<'_>, path: PathBuf) -> PyResult<PyScenario> {
    let text = files::read_text(&path)?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let read = std::cell::RefCell::new(None);
    let maps = |name: &str| -> Result<(String, String), String> {
        let map = dir.join(name);
        let text = std::fs::read_to_string(&map).map_err(|e| e.to_string())?;
        *read.borrow_mut() = Some((map.clone(), text.clone()));
        Ok((map.display().to_string(), text))
    };
    let Parsed { scenario, warnings } =
        Scenario::parse_with(&text, &path.display().to_string(), &maps).map_err(|e| errors::input(e.to_string()))?;
    warn(py, &warnings)?;
    let map = match read.into_inner() {
        Some((file, text)) => Some((files::absolute(&file)?, text)),
        None => None,
    };
    Ok(PyScenario { scenario, map })
}

/// A grid scenario from a MovingAI map (`.map`) and scenario file (`.scen`): the first
/// `agents` agents (all of them when `None`), each a robot from its start cell's centre to its
/// goal cell's, as `coati import movingai` makes it. `cell`, `radius`, `max_speed`,
/// `max_accel` and `d_safe` are the robots' (the command line's defaults).
#[pyfunction]
#[pyo3(signature = (
    map,
    scen,
    agents = None,
    radius = GridRobots::default().radius,
    cell = GridRobots::default().cell,
    max_speed = GridRobots::default().max_speed,
    max_accel = GridRobots::default().max_accel,
    d_safe = GridRobots::default().d_safe,
    name = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn import_movingai(
    py: Python<'_>,
    map: PathBuf,
    scen: PathBuf,
    #[pyo3(from_py_with = crate::options::whole::agents)] agents: Option<usize>,
    radius: f64,
    cell: f64,
    max_speed: f64,
    max_accel: f64,
    d_safe: f64,
    name: Option<String>,
) -> PyResult<PyScenario> {
    let robots = grid_robots(agents, GridRobots { cell, radius, max_speed, max_accel, d_safe })?;
    let (map_source, map_text, map_grid) = read_map(py, &map)?;
    let scen_text = files::read_text(&scen)?;
    let imported = import::movingai(&map_grid, &map_source, &scen_text, &scen.display().to_string(), agents, name)
        .map_err(|e| errors::input(e.describe(OptionNames::Keys)))?;
    imported_scenario(py, (&map, map_source, map_text, map_grid), &robots, |grid| {
        Scenario::on_grid(imported.name, imported.description, grid, robots.params(), d_safe, &imported.pairs)
    })
}

/// A grid scenario from a League of Robot Runners problem (its JSON file, which names the
/// map, agents and tasks files beside it), as `coati import lorr` makes it: the first
/// `agents` robots of the agents file, each robot's goal from its first task
/// (`goals="first-task"`) or from where its path ends in an output of the problem
/// (`goals=("from-output", OUTPUT)`); the scenario keeps the problem's timing and delays.
#[pyfunction]
#[pyo3(signature = (
    problem,
    agents = None,
    goals = None,
    radius = GridRobots::default().radius,
    cell = GridRobots::default().cell,
    max_speed = GridRobots::default().max_speed,
    max_accel = GridRobots::default().max_accel,
    d_safe = GridRobots::default().d_safe,
    name = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn import_lorr(
    py: Python<'_>,
    problem: PathBuf,
    #[pyo3(from_py_with = crate::options::whole::agents)] agents: Option<usize>,
    goals: Option<&Bound<'_, PyAny>>,
    radius: f64,
    cell: f64,
    max_speed: f64,
    max_accel: f64,
    d_safe: f64,
    name: Option<String>,
) -> PyResult<PyScenario> {
    use coati_model::lorr::{self, Goals, ImportSources, LorrProblem};
    let from_output: Option<PathBuf> = match goals {
        None => None,
        Some(g) => match (g.extract::<String>(), g.extract::<(String, PathBuf)>()) {
            (Ok(s), _) if s == "first-task" => None,
            (_, Ok((kind, path))) if kind == "from-output" => Some(path),
            _ => {
                return Err(errors::input(
                    "goals: use \"first-task\" or (\"from-output\", OUTPUT) naming an output of this problem",
                ));
            }
        },
    };
    let robots = grid_robots(agents, GridRobots { cell, radius, max_speed, max_accel, d_safe })?;
    let problem_source = problem.display().to_string();
    let parsed_problem =
        LorrProblem::parse(&files::read_text(&problem)?, &problem_source).map_err(|e| errors::input(e.to_string()))?;
    let dir = problem.parent().map(Path::to_path_buf).unwrap_or_default();
    let (map_path, agents_path) = (dir.join(&parsed_problem.map_file), dir.join(&parsed_problem.agent_file));
    let (map_source, map_text, map_grid) = read_map(py, &map_path)?;
    let agents_text = files::read_text(&agents_path)?;
    let agents_source = agents_path.display().to_string();
    let (map_name, problem_name) = (import::file_name(&map_source), import::file_name(&problem_source));
    let sources = ImportSources {
        problem: &parsed_problem,
        problem_name: &problem_name,
        map: &map_grid,
        map_name: &map_name,
        agents_text: &agents_text,
        agents_source: &agents_source,
    };
    let goals_path = from_output.clone().unwrap_or_else(|| dir.join(&parsed_problem.task_file));
    let (text, source) = (files::read_text(&goals_path)?, goals_path.display().to_string());
    let goals = match from_output {
        None => Goals::FirstTask { text: &text, source: &source },
        Some(_) => Goals::FromOutput { text: &text, source: &source },
    };
    let imported = lorr::import(&sources, agents, goals).map_err(|e| errors::input(e.to_string()))?;
    warn(py, &imported.warnings)?;
    let name = name.unwrap_or(imported.name);
    imported_scenario(py, (&map_path, map_source, map_text, map_grid), &robots, |grid| {
        let mut built = Scenario::on_grid(name, imported.description, grid, robots.params(), d_safe, &imported.pairs);
        built.lorr = Some(imported.info);
        built
    })
}

/// Reads a MovingAI map file for an import: its name for messages, its text and the map;
/// its warnings go to Python's `warnings`.
fn read_map(py: Python<'_>, path: &Path) -> PyResult<(String, String, GridMap)> {
    let text = files::read_text(path)?;
    let source = path.display().to_string();
    let parsed = GridMap::parse(&text, &source).map_err(|e| errors::input(e.to_string()))?;
    warn(py, &parsed.warnings)?;
    Ok((source, text, parsed.map))
}

/// The grid scenario an import makes, read back as the command line reads the file it
/// writes: the scenario is the one a later `load_scenario` of the written file gives, with
/// the reader's warnings.
fn imported_scenario(
    py: Python<'_>,
    (map_path, map_source, map_text, map): (&Path, String, String, GridMap),
    robots: &GridRobots,
    built: impl FnOnce(GridSource) -> Scenario,
) -> PyResult<PyScenario> {
    let file = files::absolute(map_path)?;
    let grid = GridSource { path: files::relative_path(&file, Path::new(""))?, cell: robots.cell, map, rects: 0 };
    let built = built(grid);
    let maps = |_: &str| -> Result<(String, String), String> { Ok((map_source.clone(), map_text.clone())) };
    let Parsed { scenario, warnings } =
        Scenario::parse_with(&built.to_toml(), "the scenario", &maps).map_err(|e| errors::input(e.to_string()))?;
    warn(py, &warnings)?;
    Ok(PyScenario { scenario, map: Some((file, map_text)) })
}

/// The robots of an import, checked as the command line checks its flags.
fn grid_robots(agents: Option<usize>, robots: GridRobots) -> PyResult<GridRobots> {
    if agents == Some(0) {
        return Err(errors::input("agents: must be at least 1, got 0; leave it out for every agent"));
    }
    robots.validate().map_err(errors::option)?;
    Ok(robots)
}
