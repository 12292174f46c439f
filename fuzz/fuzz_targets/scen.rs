//! `parse_scen` on any text: the agents or the problems, never a panic. Agents that parse are
//! checked against the bundled `random-32-32-10` map as the MAPF commands check them before
//! planning, and when the first rows pass, PIBT plans them and its plan passes the checker.
#![no_main]

use coati_model::control::Control;
use coati_planner::pibt::{self, PibtOptions};
use coati_model::mapf::{Cell, GridMap, MapfError, check, check_agents, parse_scen};
use libfuzzer_sys::fuzz_target;
use std::sync::LazyLock;

static MAP: LazyLock<GridMap> = LazyLock::new(|| {
    match GridMap::parse(include_str!("../../scenarios/mapf/random-32-32-10.map"), "random-32-32-10.map") {
        Ok(p) => p.map,
        Err(e) => panic!("the bundled map does not parse: {e}"),
    }
});

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let agents = match parse_scen(&text, "fuzz.scen") {
        Ok(agents) => agents,
        Err(e) => {
            assert!(!e.problems.is_empty(), "an error without a problem");
            let _ = e.to_string();
            return;
        }
    };
    assert!(!agents.is_empty());
    let first = &agents[..agents.len().min(8)];
    if let Err(e) = check_agents(first, &MAP, "fuzz.scen") {
        assert!(!e.problems.is_empty(), "a failed check without a problem");
        let _ = e.to_string();
        return;
    }
    let (starts, goals): (Vec<Cell>, Vec<Cell>) = first.iter().map(|a| (a.start, a.goal)).unzip();
    let opts = PibtOptions { seed: 1, max_steps: Some(256), ..Default::default() };
    match pibt::plan(&MAP, &starts, &goals, &opts, &Control::NONE) {
        Ok(paths) => {
            let r = check::check(&MAP, &paths, 16);
            assert!(r.is_valid(), "PIBT's plan has findings: {:?}", r.findings);
            assert!(check::check_endpoints(&paths, &starts, &goals, 16).is_valid());
        }
        // The map has free cells walled off from the rest.
        Err(MapfError::StepLimit { .. } | MapfError::Unreachable { .. }) => {}
        Err(e) => panic!("agents that passed check_agents cannot be planned: {e}"),
    }
});
