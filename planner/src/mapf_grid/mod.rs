//! What the grid planners (PIBT, LaCAM) share: the free cells as a graph, the checks of an
//! instance, the distance tables within a memory budget, the physical rule of moves, and the refinement
//! of a solution by large neighbourhoods.

pub mod distance;
pub mod graph;
pub mod physical;
pub mod refine;
