//! What the grid planners (PIBT, LaCAM) share: the free cells as a graph, the checks of an
//! instance, the distance tables within a memory budget, and the physical rule of moves.

pub mod distance;
pub mod graph;
pub mod physical;
