//! The cell-neighbour graph: cells are nodes, cells sharing a lateral face are joined.

use petgraph::graph::{NodeIndex, UnGraph};

use super::index::{MeshIndex, NO_CELL};
use super::storage::FaceKind;

/// Undirected graph of cells (node i = dense cell i) joined across shared lateral faces.
pub struct NeighbourGraph {
    /// Node i is dense cell i.
    pub graph: UnGraph<(), ()>,
}

impl NeighbourGraph {
    /// The graph of the cells of `index` (one edge per shared lateral face).
    pub fn build(index: &MeshIndex) -> Self {
        let mut graph = UnGraph::with_capacity(index.cell_count(), index.face_count());
        for _ in 0..index.cell_count() {
            graph.add_node(());
        }
        for f in 0..index.face_count() {
            let [a, b] = index.face_cells[f];
            if index.face_kind[f] == FaceKind::Lateral && a != NO_CELL && b != NO_CELL {
                graph.add_edge(NodeIndex::new(a as usize), NodeIndex::new(b as usize), ());
            }
        }
        Self { graph }
    }

    /// Sorted neighbours of `cell`.
    pub fn neighbours(&self, cell: usize) -> Vec<usize> {
        let mut n: Vec<usize> = self
            .graph
            .neighbors(NodeIndex::new(cell))
            .map(|n| n.index())
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// Graph distance from the nearest of `sources` to every cell (`usize::MAX` if unreachable).
    pub fn distances_from(&self, sources: &[usize]) -> Vec<usize> {
        let mut distance = vec![usize::MAX; self.graph.node_count()];
        let mut frontier: Vec<usize> = sources.to_vec();
        for &s in sources {
            distance[s] = 0;
        }
        let mut d = 0;
        while !frontier.is_empty() {
            d += 1;
            let mut next = Vec::new();
            for &c in &frontier {
                for n in self.graph.neighbors(NodeIndex::new(c)) {
                    if distance[n.index()] == usize::MAX {
                        distance[n.index()] = d;
                        next.push(n.index());
                    }
                }
            }
            frontier = next;
        }
        distance
    }
}

/// Number of lateral faces (sides) of each cell.
pub fn cell_sides(index: &MeshIndex) -> Vec<usize> {
    (0..index.cell_count())
        .map(|c| {
            index
                .cell_faces(c)
                .filter(|&(f, _)| index.face_kind[f] == FaceKind::Lateral)
                .count()
        })
        .collect()
}

/// Smallest and largest side counts [`side_fractions`] reports (the largest counts that many or
/// more).
pub const SIDES: std::ops::RangeInclusive<usize> = 3..=9;

/// Fractions of cells with 3, 4, …, ≥ 9 sides ([`SIDES`]; a cell with fewer than 3 counts as 3),
/// and the mean number of sides.
pub fn side_fractions(index: &MeshIndex) -> (Vec<f64>, f64) {
    side_fractions_of(index, |_| true)
}

/// [`side_fractions`] of the cells `keep` accepts (all fractions 0 and mean 0 if none).
pub fn side_fractions_of(index: &MeshIndex, keep: impl Fn(usize) -> bool) -> (Vec<f64>, f64) {
    let sides: Vec<usize> = (cell_sides(index).into_iter().enumerate())
        .filter(|&(c, _)| keep(c))
        .map(|(_, s)| s)
        .collect();
    let n = sides.len().max(1) as f64;
    let (low, high) = (*SIDES.start(), *SIDES.end());
    let mut counts = vec![0usize; high - low + 1];
    for &s in &sides {
        counts[s.clamp(low, high) - low] += 1;
    }
    let mean = sides.iter().sum::<usize>() as f64 / n;
    (counts.iter().map(|&c| c as f64 / n).collect(), mean)
}

/// Whether each cell touches the free boundary: it has a lateral face no other cell shares.
pub fn on_free_boundary(index: &MeshIndex) -> Vec<bool> {
    (0..index.cell_count())
        .map(|c| {
            (index.cell_faces(c)).any(|(f, _)| {
                index.face_kind[f] == FaceKind::Lateral && index.face_cell_count(f) == 1
            })
        })
        .collect()
}

/// Topological defects relative to a regular coordination: the cells whose number of sides
/// (lateral faces) is not `regular_sides` (6 for a hexagonal tissue, 4 for a square one).
pub fn defect_cells(index: &MeshIndex, regular_sides: usize) -> Vec<usize> {
    cell_sides(index)
        .iter()
        .enumerate()
        .filter(|(_, &s)| s != regular_sides)
        .map(|(c, _)| c)
        .collect()
}
