//! `GridMap::parse` on any text: the map or its problems, never a panic. A map that parses is
//! then used the way the MAPF commands use one: its counts add up, every neighbour is a free
//! adjacent cell, and on small maps a random instance that PIBT plans passes the checker.
#![no_main]

use coati_model::control::Control;
use coati_planner::pibt::{self, PibtOptions};
use coati_model::mapf::{GridMap, MapfError, check};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let parsed = match GridMap::parse(&text, "fuzz.map") {
        Ok(parsed) => parsed,
        Err(e) => {
            assert!(!e.problems.is_empty(), "an error without a problem");
            let _ = e.to_string();
            return;
        }
    };
    let m = parsed.map;
    assert_eq!(m.blocked.len(), m.width as usize * m.height as usize);
    assert_eq!(m.free_count() + m.blocked_count(), m.cells());
    if m.cells() > 4096 {
        return;
    }
    for i in 0..m.cells() {
        let c = m.cell(i);
        assert_eq!(m.index(c), Some(i));
        assert_eq!(m.is_free(c.0, c.1), !m.blocked[i]);
        for n in m.neighbours(c) {
            assert!(m.is_free(n.0, n.1), "{n:?} is a neighbour of {c:?} but not free");
            assert_eq!(c.0.abs_diff(n.0) + c.1.abs_diff(n.1), 1, "{n:?} is not next to {c:?}");
        }
    }
    let agents = (m.free_count() / 4).min(8);
    let Ok((starts, goals)) = pibt::random_instance(&m, agents, data.len() as u64) else { return };
    let opts = PibtOptions { seed: 0, max_steps: Some(256), ..Default::default() };
    match pibt::plan(&m, &starts, &goals, &opts, &Control::NONE) {
        Ok(paths) => {
            let r = check::check(&m, &paths, 16);
            assert!(r.is_valid(), "PIBT's plan has findings: {:?}", r.findings);
            assert!(check::check_endpoints(&paths, &starts, &goals, 16).is_valid());
        }
        Err(MapfError::StepLimit { .. }) => {}
        Err(e) => panic!("a random instance of the map cannot be planned: {e}"),
    }
});
