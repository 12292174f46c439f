//! What stays on the map once it happened, cut by time: the paths driven so far
//! ([`Trails`]) and where contacts began ([`Markers`]). Entity `<path>/<k>` holds steps
//! `k·W ..< (k+1)·W` (W = [`TRAIL_WINDOW`]), each row everything of its window up to that
//! step, so the data grows with W times the number of steps, not with its square.

use crate::TRAIL_WINDOW;
use crate::style::xy;
use coati_planner::Vec2;

/// A robot has moved when it is this far from the last point of its trail (map units).
const MOVED: f64 = 1e-3;

/// A line strip's points.
pub(crate) type Strip = Vec<[f32; 2]>;

/// Rows of entities cut by time waiting to be sent, and how many windows have been sent
/// before (a window's style is logged once, with its first rows).
pub(crate) struct Windows<T> {
    rows: Vec<(usize, i64, T)>,
    sent: usize,
    /// The window of the last step entered.
    current: Option<usize>,
}

/// One window's rows to send: (step, row), and whether the window was never sent before.
pub(crate) struct Window<T> {
    pub index: usize,
    pub rows: Vec<(i64, T)>,
    pub new: bool,
}

impl<T> Default for Windows<T> {
    fn default() -> Self {
        Windows { rows: Vec::new(), sent: 0, current: None }
    }
}

impl<T> Windows<T> {
    /// Whether `step` begins another window than the steps entered before.
    fn enter(&mut self, step: i64) -> bool {
        let window = Some(step as usize / TRAIL_WINDOW);
        std::mem::replace(&mut self.current, window) != window
    }

    /// Adds the row of `step`, or replaces it when `step` already has one.
    fn set(&mut self, step: i64, row: T) {
        let window = step as usize / TRAIL_WINDOW;
        match self.rows.last_mut() {
            Some(last) if last.1 == step => last.2 = row,
            _ => self.rows.push((window, step, row)),
        }
    }

    /// The waiting rows by window, in order.
    pub(crate) fn take(&mut self) -> Vec<Window<T>> {
        let mut out: Vec<Window<T>> = Vec::new();
        for (index, step, row) in self.rows.drain(..) {
            match out.last_mut() {
                Some(w) if w.index == index => w.rows.push((step, row)),
                _ => out.push(Window { index, rows: vec![(step, row)], new: index + 1 > self.sent }),
            }
        }
        if let Some(w) = out.last() {
            self.sent = self.sent.max(w.index + 1);
        }
        out
    }
}

/// The robots' paths so far: entity `world/trails/<k>` holds one strip per robot for its
/// window, starting where the previous window's ended. Each row is every robot's strip of
/// the window as it stands at that step.
pub(crate) struct Trails {
    last: Vec<Option<Vec2>>,
    strips: Vec<Strip>,
    pub rows: Windows<Vec<Strip>>,
}

impl Trails {
    pub(crate) fn new(robots: usize) -> Trails {
        Trails { last: vec![None; robots], strips: vec![Vec::new(); robots], rows: Windows::default() }
    }

    pub(crate) fn visit(&mut self, step: i64, positions: impl Iterator<Item = Vec2>) {
        if self.rows.enter(step) {
            for strip in &mut self.strips {
                let end = strip.last().copied();
                strip.clear();
                strip.extend(end);
            }
        }
        let mut moved = false;
        for ((p, last), strip) in positions.zip(&mut self.last).zip(&mut self.strips) {
            if last.is_some_and(|q| q.dist(p) < MOVED) {
                continue;
            }
            *last = Some(p);
            strip.push(xy(p));
            moved = true;
        }
        if moved {
            self.rows.set(step, self.strips.clone());
        }
    }
}

/// The contact markers: entity `world/contacts/<k>` holds the markers of the episodes that
/// started in its window. Its row at a step where one started holds every marker of the
/// window so far, so a marker stays in view from its start on, and the entities grow with
/// the steps, not with the contacts.
#[derive(Default)]
pub(crate) struct Markers {
    points: Vec<[f32; 2]>,
    labels: Vec<String>,
    pub rows: Windows<(Vec<[f32; 2]>, Vec<String>)>,
}

impl Markers {
    pub(crate) fn add(&mut self, step: i64, at: [f32; 2], label: String) {
        if self.rows.enter(step) {
            self.points.clear();
            self.labels.clear();
        }
        self.points.push(at);
        self.labels.push(label);
        // Episodes that start at one step share its row.
        self.rows.set(step, (self.points.clone(), self.labels.clone()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markers_accumulate_within_a_window_and_share_a_step_row() {
        let mut m = Markers::default();
        m.add(3, [1.0, 1.0], "a".into());
        m.add(3, [2.0, 2.0], "b".into());
        m.add(10, [3.0, 3.0], "c".into());
        let sent = m.rows.take();
        assert_eq!(sent.len(), 1, "one window so far");
        let Window { index, rows, new } = &sent[0];
        assert_eq!((*index, *new), (0, true));
        let steps: Vec<i64> = rows.iter().map(|(s, _)| *s).collect();
        assert_eq!(steps, [3, 10], "two episodes at step 3 share its row");
        assert_eq!(rows[0].1.1, ["a", "b"]);
        assert_eq!(rows[1].1.0, [[1.0, 1.0], [2.0, 2.0], [3.0, 3.0]], "a row holds every marker of its window so far");

        // Later rows of a sent window are not new; the next window starts empty.
        m.add(20, [4.0, 4.0], "d".into());
        m.add(TRAIL_WINDOW as i64 + 1, [5.0, 5.0], "e".into());
        let sent = m.rows.take();
        let summary: Vec<(usize, usize, bool)> = sent.iter().map(|w| (w.index, w.rows.len(), w.new)).collect();
        assert_eq!(summary, [(0, 1, false), (1, 1, true)]);
        assert_eq!(sent[0].rows[0].1.0.len(), 4, "window 0 keeps its earlier markers");
        assert_eq!(sent[1].rows[0].1.1, ["e"], "window 1 holds only its own");
    }
}
