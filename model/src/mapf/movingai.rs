//! MovingAI's grid map (`.map`) format, the maps of the MAPF benchmark (Stern et al., SoCS 2019; movingai.com/benchmarks/formats.html).
//!
//! A map is `type octile`, `height H`, `width W`, `map`, then exactly H rows of W characters.
//! coati plans and checks 4-connected moves on a grid of free and blocked cells, so each
//! character is read as one of the two:
//!
//! | character | MovingAI's meaning | coati | LaCAM | EECBS |
//! |---|---|---|---|---|
//! | `.` `G` | passable terrain | free | free | `.` free, `G` blocked |
//! | `@` `O` | out of bounds | blocked | `@` blocked, `O` free | blocked |
//! | `T` | trees, impassable | blocked | blocked | blocked |
//! | `S` | swamp, passable from terrain | free | free | blocked |
//! | `W` | water, passable only from water | blocked | free | blocked |
//!
//! `S` is free because MovingAI lets an agent walk onto swamp from ordinary ground; `W` is
//! blocked because water is traversable only from other water, which a free/blocked grid cannot
//! express, and blocking it never lets a plan through a cell the benchmark forbids. Since the
//! solvers disagree on `G`, `O`, `S` and `W` (LaCAM blocks only `@` and `T`, EECBS everything
//! but `.`), a map holding any of them parses with a warning naming how many cells coati reads
//! which way: a plan from such a solver may be judged against a different map than it used.
//! The benchmark maps use `.`, `@` and `T` only.

use super::{Cell, Problems, column, lines, shown};
use crate::input::InputError;

/// A grid map: `blocked[y * width + x]` for the cell `(x, y)`.
///
/// `blocked` has `width * height` entries in a map from [`GridMap::parse`]; in one built by
/// hand, a cell beyond the end of `blocked` counts as off the map, so no query panics.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GridMap {
    pub width: u32,
    pub height: u32,
    /// Row-major, one entry per cell.
    pub blocked: Vec<bool>,
}

/// A map read from a file, with what coati read differently from some solver.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParsedMap {
    pub map: GridMap,
    pub warnings: Vec<String>,
}

/// The map characters and how coati reads them (`true`: blocked).
/// `E` is the League of Robot Runners' emitter cell (its warehouse maps use it; its `S`,
/// a service point, and `T` read as MovingAI's swamp and tree).
const TERRAIN: [(char, bool); 8] =
    [('.', false), ('G', false), ('S', false), ('@', true), ('O', true), ('T', true), ('W', true), ('E', false)];

const LEGEND: &str = "'.', 'G', 'S' and 'E' are free, '@', 'O', 'T' and 'W' blocked";

impl GridMap {
    /// Reads a MovingAI `.map`. Tolerates `\r\n` line ends and a final newline; anything else
    /// out of the format (another header, a row of the wrong length, an unknown character, a
    /// line after the last row) is a problem naming its line and column.
    ///
    /// One function: a single pass over the file in the order of its format (header lines,
    /// `map`, the rows), each part commented where it starts; split, the parts would share the
    /// cursor, the problems and the map under construction.
    pub fn parse(text: &str, source: &str) -> Result<ParsedMap, InputError> {
        let mut problems = Problems::default();
        let mut it = lines(text);
        let mut header = |key: &str| -> Option<(usize, &str)> {
            let line = it.next();
            if line.is_none() {
                let msg = format!(
                    "the file ends before the `{key}` line; a map begins with `type octile`, `height H`, `width W`, `map`"
                );
                problems.push(None, String::new(), msg);
            }
            line
        };
        let ty = header("type");
        let height = ty.and_then(|_| header("height"));
        let width = height.and_then(|_| header("width"));
        let map_line = width.and_then(|_| header("map"));
        let (Some(ty), Some(height), Some(width), Some(map_line)) = (ty, height, width, map_line) else {
            return Err(problems.into_error(source));
        };
        if ty.1 != "type octile" {
            let msg = match ty.1.strip_prefix("type ") {
                Some(other) => format!("unknown map type {other:?}; coati reads `type octile` grid maps"),
                None => format!("expected `type octile`, the first line of a MovingAI map, found {:?}", ty.1),
            };
            problems.at(ty.0, 1, "type", msg);
        }
        let h = header_number(&mut problems, height, "height");
        let w = header_number(&mut problems, width, "width");
        if map_line.1 != "map" {
            problems.at(
                map_line.0,
                1,
                "map",
                format!("expected the line `map` before the rows, found {:?}", map_line.1),
            );
        }
        let (Some(w), Some(h)) = (w, h) else {
            return Err(problems.into_error(source));
        };
        // Grows with the cells actually present (a row of the wrong length is not padded), so a
        // huge declared size costs nothing.
        let mut blocked = Vec::with_capacity((w as usize).saturating_mul(h as usize).min(text.len()));
        let mut counts = [0usize; TERRAIN.len()];
        let w_cells = w as usize;
        let mut rows = 0u32;
        let mut last_line = map_line.0;
        for (n, row) in it.by_ref() {
            last_line = n;
            if rows == h {
                let extra = 1 + it.count();
                let msg = format!(
                    "{extra} line{} after the {h} map rows (height {h}); remove {} or correct the height",
                    if extra == 1 { "" } else { "s" },
                    if extra == 1 { "it" } else { "them" }
                );
                problems.at(n, 1, "map", msg);
                break;
            }
            rows += 1;
            let mut found = 0usize;
            let mut unknown: Option<(usize, char)> = None;
            let mut others = 0usize;
            for (offset, c) in row.char_indices() {
                found += 1;
                let is_blocked = match TERRAIN.iter().position(|&(t, _)| t == c) {
                    Some(k) => {
                        counts[k] += 1;
                        TERRAIN[k].1
                    }
                    None => {
                        match unknown {
                            None => unknown = Some((column(row, offset), c)),
                            Some(_) => others += 1,
                        }
                        true
                    }
                };
                if found <= w_cells {
                    blocked.push(is_blocked);
                }
            }
            if found != w_cells {
                let col = if found > w_cells { w_cells + 1 } else { found + 1 };
                problems.at(
                    n,
                    col,
                    format!("map row {}", rows - 1),
                    format!("expected {w} characters (width {w}), found {found}"),
                );
            }
            if let Some((col, c)) = unknown {
                let more = if others > 0 { format!(" (and {others} more on this line)") } else { String::new() };
                problems.at(
                    n,
                    col,
                    format!("map row {}", rows - 1),
                    format!("unknown character {}{more}; {LEGEND}", shown(c)),
                );
            }
        }
        if rows < h {
            let msg = format!(
                "the file ends after {rows} of the {h} map rows (height {h}); add the missing rows or correct the height"
            );
            problems.at(last_line + 1, 1, "map", msg);
        }
        problems.finish(source)?;
        let mut warnings = Vec::new();
        let plural = |n: usize| if n == 1 { "" } else { "s" };
        for (ch, n, how) in [
            ('G', counts[1], "free, as MovingAI defines them (EECBS reads them as blocked)"),
            (
                'S',
                counts[2],
                "free: MovingAI lets agents enter swamp from ordinary ground, and the League of Robot Runners' service points are free cells (EECBS reads them as blocked)",
            ),
            ('O', counts[4], "blocked, as MovingAI defines them (LaCAM reads them as free)"),
            (
                'W',
                counts[6],
                "blocked: MovingAI allows moves between water cells only, which a free/blocked grid cannot express (LaCAM reads them as free)",
            ),
        ] {
            if n > 0 {
                warnings.push(format!("{source}: {n} cell{} {ch:?} read as {how}", plural(n)));
            }
        }
        Ok(ParsedMap { map: GridMap { width: w, height: h, blocked }, warnings })
    }

    pub fn cells(&self) -> usize {
        self.blocked.len()
    }

    pub fn free_count(&self) -> usize {
        self.blocked.iter().filter(|b| !**b).count()
    }

    pub fn blocked_count(&self) -> usize {
        self.cells() - self.free_count()
    }

    /// Whether `(x, y)` lies on the map.
    pub fn contains(&self, (x, y): Cell) -> bool {
        x < self.width && y < self.height
    }

    /// The row-major index of a cell on the map.
    pub fn index(&self, c: Cell) -> Option<usize> {
        let i = c.1 as usize * self.width as usize + c.0 as usize;
        (self.contains(c) && i < self.blocked.len()).then_some(i)
    }

    /// The cell of a row-major index (`index < cells()`).
    pub fn cell(&self, index: usize) -> Cell {
        let w = self.width.max(1) as usize;
        ((index % w) as u32, (index / w) as u32)
    }

    /// Whether `(x, y)` is on the map and free; cells off the map are not.
    pub fn is_free(&self, x: u32, y: u32) -> bool {
        self.index((x, y)).is_some_and(|i| !self.blocked[i])
    }

    /// The blocked cells as few rectangles, each `(first cell, last cell)` inclusive: every
    /// blocked cell in exactly one. A row's runs of blocked cells, each grown down while the
    /// rows below have the same run uncovered; rows are scanned from the top, runs from the
    /// left, so the same map always gives the same rectangles.
    pub fn rectangles(&self) -> Vec<(Cell, Cell)> {
        let (w, h) = (self.width as usize, self.height as usize);
        let blocked = |x: usize, y: usize| self.blocked.get(y * w + x).copied().unwrap_or(false);
        let mut covered = vec![false; w * h];
        let mut out = Vec::new();
        for y in 0..h {
            let mut x = 0;
            while x < w {
                if !blocked(x, y) || covered[y * w + x] {
                    x += 1;
                    continue;
                }
                let x0 = x;
                while x < w && blocked(x, y) && !covered[y * w + x] {
                    x += 1;
                }
                let x1 = x - 1;
                let mut y1 = y;
                while y1 + 1 < h && (x0..=x1).all(|c| blocked(c, y1 + 1) && !covered[(y1 + 1) * w + c]) {
                    y1 += 1;
                }
                for yy in y..=y1 {
                    covered[yy * w + x0..=yy * w + x1].fill(true);
                }
                out.push(((x0 as u32, y as u32), (x1 as u32, y1 as u32)));
            }
        }
        out
    }

    /// The free 4-neighbours of `c`, in the fixed order +x, -x, +y, -y.
    pub fn neighbours(&self, (x, y): Cell) -> impl Iterator<Item = Cell> + '_ {
        let steps = [
            (x.checked_add(1), Some(y)),
            (x.checked_sub(1), Some(y)),
            (Some(x), y.checked_add(1)),
            (Some(x), y.checked_sub(1)),
        ];
        steps.into_iter().filter_map(|(x, y)| Some((x?, y?))).filter(|&(x, y)| self.is_free(x, y))
    }
}

/// Reads `height H` or `width W`: the key, one space, a positive whole number.
fn header_number(problems: &mut Problems, (n, line): (usize, &str), key: &str) -> Option<u32> {
    let Some(value) = line.strip_prefix(key).and_then(|v| v.strip_prefix(' ')) else {
        problems.at(
            n,
            1,
            key,
            format!("expected `{key} N`, found {line:?}; the header is `type octile`, `height H`, `width W`, `map`"),
        );
        return None;
    };
    let digits = value.bytes().all(|b| b.is_ascii_digit());
    match value.parse::<u32>() {
        Ok(v) if v > 0 && digits => Some(v),
        Ok(_) if digits => {
            problems.at(n, key.len() + 2, key, format!("must be at least 1, got {value}"));
            None
        }
        _ => {
            problems.at(n, key.len() + 2, key, format!("expected a whole number of cells below 2^32, found {value:?}"));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map_errors(text: &str) -> Vec<String> {
        match GridMap::parse(text, "m.map") {
            Ok(_) => panic!("expected problems for {text:?}"),
            Err(e) => e.to_string().lines().skip(1).map(|l| l.trim().to_string()).collect(),
        }
    }

    const TINY: &str = "type octile\nheight 2\nwidth 3\nmap\n.@.\nT..\n";

    #[test]
    fn tiny_map_parses_exactly() {
        let p = GridMap::parse(TINY, "m.map").unwrap();
        assert_eq!(p.map, GridMap { width: 3, height: 2, blocked: vec![false, true, false, true, false, false] });
        assert!(p.warnings.is_empty());
        assert_eq!((p.map.free_count(), p.map.blocked_count(), p.map.cells()), (4, 2, 6));
        assert!(p.map.is_free(2, 0) && !p.map.is_free(1, 0) && !p.map.is_free(3, 0) && !p.map.is_free(0, 2));
        assert_eq!(p.map.neighbours((1, 1)).collect::<Vec<_>>(), vec![(2, 1)]);
        assert_eq!(p.map.neighbours((0, 0)).collect::<Vec<_>>(), Vec::<Cell>::new());
        assert_eq!(p.map.neighbours((2, 1)).collect::<Vec<_>>(), vec![(1, 1), (2, 0)]);
        assert_eq!((p.map.index((2, 1)), p.map.cell(5), p.map.index((3, 1))), (Some(5), (2, 1), None));
        // A map built by hand with too few entries: the missing cells are off the map.
        let short = GridMap { width: 3, height: 2, blocked: vec![false; 4] };
        assert_eq!((short.index((0, 1)), short.index((1, 1)), short.is_free(2, 1)), (Some(3), None, false));
        assert_eq!(GridMap { width: 0, height: 0, blocked: vec![false] }.cell(0), (0, 0));
        // `\r\n` and no final newline read the same.
        assert_eq!(GridMap::parse(&TINY.replace('\n', "\r\n"), "m.map").unwrap(), p);
        assert_eq!(GridMap::parse(TINY.trim_end(), "m.map").unwrap(), p);
    }

    #[test]
    fn blocked_cells_become_few_rectangles_covering_each_cell_once() {
        let m =
            GridMap::parse("type octile\nheight 4\nwidth 5\nmap\n@@.@@\n@@.@@\n.....\n.@@@.\n", "m.map").unwrap().map;
        assert_eq!(m.rectangles(), vec![((0, 0), (1, 1)), ((3, 0), (4, 1)), ((1, 3), (3, 3))]);
        for name in ["random-32-32-10.map", "warehouse-20-40-10-2-2.map"] {
            let text =
                std::fs::read_to_string(format!("{}/../scenarios/mapf/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
            let m = GridMap::parse(&text, name).unwrap().map;
            let mut count = vec![0u8; m.cells()];
            for ((x0, y0), (x1, y1)) in m.rectangles() {
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        count[m.index((x, y)).unwrap()] += 1;
                    }
                }
            }
            for (i, &c) in count.iter().enumerate() {
                assert_eq!(c, u8::from(m.blocked[i]), "{name}: cell {:?}", m.cell(i));
            }
        }
    }

    #[test]
    fn rare_terrain_is_read_as_documented_with_warnings() {
        let p = GridMap::parse("type octile\nheight 2\nwidth 4\nmap\nSSGW\nO..W\n", "m.map").unwrap();
        assert_eq!(p.map.blocked, vec![false, false, false, true, true, false, false, true]);
        assert_eq!(
            p.warnings,
            vec![
                "m.map: 1 cell 'G' read as free, as MovingAI defines them (EECBS reads them as blocked)",
                "m.map: 2 cells 'S' read as free: MovingAI lets agents enter swamp from ordinary ground, and the League of Robot Runners' service points are free cells (EECBS reads them as blocked)",
                "m.map: 1 cell 'O' read as blocked, as MovingAI defines them (LaCAM reads them as free)",
                "m.map: 2 cells 'W' read as blocked: MovingAI allows moves between water cells only, which a free/blocked grid cannot express (LaCAM reads them as free)",
            ]
        );
    }

    /// Each bad map, and the exact problem lines it gives.
    #[test]
    fn bad_maps_name_line_column_and_fix() {
        let cases: &[(&str, &str, &[&str])] = &[
            (".@.\n", ".@\n", &["m.map:5:3: map row 0: expected 3 characters (width 3), found 2"]),
            (".@.\n", ".@..\n", &["m.map:5:4: map row 0: expected 3 characters (width 3), found 4"]),
            (
                "T..\n",
                "Tx.\n",
                &[
                    "m.map:6:2: map row 1: unknown character 'x'; '.', 'G', 'S' and 'E' are free, '@', 'O', 'T' and 'W' blocked",
                ],
            ),
            (
                "T..\n",
                "T\t?\n",
                &[
                    "m.map:6:2: map row 1: unknown character '\\t' (and 1 more on this line); '.', 'G', 'S' and 'E' are free, '@', 'O', 'T' and 'W' blocked",
                ],
            ),
            (
                "T..\n",
                "Té.\n",
                &[
                    "m.map:6:2: map row 1: unknown character 'é'; '.', 'G', 'S' and 'E' are free, '@', 'O', 'T' and 'W' blocked",
                ],
            ),
            (
                "T..\n",
                "",
                &[
                    "m.map:6:1: map: the file ends after 1 of the 2 map rows (height 2); add the missing rows or correct the height",
                ],
            ),
            (
                "T..\n",
                "T..\n...\n\n",
                &["m.map:7:1: map: 2 lines after the 2 map rows (height 2); remove them or correct the height"],
            ),
            (
                "type octile",
                "type tile",
                &["m.map:1:1: type: unknown map type \"tile\"; coati reads `type octile` grid maps"],
            ),
            (
                "height 2",
                "height: 2",
                &[
                    "m.map:2:1: height: expected `height N`, found \"height: 2\"; the header is `type octile`, `height H`, `width W`, `map`",
                ],
            ),
            ("width 3", "width 0", &["m.map:3:7: width: must be at least 1, got 0"]),
            ("width 3", "width 3x", &["m.map:3:7: width: expected a whole number of cells below 2^32, found \"3x\""]),
            ("width 3", "width +3", &["m.map:3:7: width: expected a whole number of cells below 2^32, found \"+3\""]),
            (
                "width 3",
                "width 99999999999",
                &["m.map:3:7: width: expected a whole number of cells below 2^32, found \"99999999999\""],
            ),
            ("map\n", "mapp\n", &["m.map:4:1: map: expected the line `map` before the rows, found \"mapp\""]),
        ];
        for (from, to, expected) in cases {
            assert!(TINY.contains(from), "TINY lacks {from:?}");
            let errs = map_errors(&TINY.replacen(from, to, 1));
            assert_eq!(&errs, expected, "case {to:?}");
        }
        assert_eq!(
            map_errors("type octile\nheight 2\n"),
            [
                "m.map: the file ends before the `width` line; a map begins with `type octile`, `height H`, `width W`, `map`"
            ]
        );
        assert_eq!(
            map_errors(""),
            [
                "m.map: the file ends before the `type` line; a map begins with `type octile`, `height H`, `width W`, `map`"
            ]
        );
    }

    // Found with the `map` fuzz target: a row of the wrong length was padded to the declared
    // width, so a header of `width 49848310` and a few short rows allocated rows x 49,848,310
    // cells and ran out of memory. Short rows are no longer padded (the map is an error anyway).
    #[test]
    fn short_rows_of_a_huge_declared_width_allocate_nothing() {
        let text = format!("type octile\nheight 164\nwidth 4000000000\nmap\n{}", "T.\n".repeat(164));
        let e = GridMap::parse(&text, "m.map").unwrap_err();
        assert_eq!(e.problems[0].message, "expected 4000000000 characters (width 4000000000), found 2");
        assert_eq!(e.problems.last().unwrap().message, "and 144 more problems not shown");
    }

    #[test]
    fn a_hostile_map_reports_a_bounded_number_of_problems() {
        let text = format!("type octile\nheight 5000\nwidth 2\nmap\n{}", "x\n".repeat(5000));
        let e = GridMap::parse(&text, "m.map").unwrap_err();
        assert_eq!(e.problems.len(), super::super::MAX_PROBLEMS + 1);
        assert_eq!(e.problems.last().unwrap().message, "and 9980 more problems not shown");
        // A declared size far beyond the rows present allocates nothing for it.
        let e = GridMap::parse("type octile\nheight 4000000000\nwidth 4000000000\nmap\n", "m.map").unwrap_err();
        assert_eq!(
            e.problems[0].message,
            "the file ends after 0 of the 4000000000 map rows (height 4000000000); add the missing rows or correct the height"
        );
    }
}
