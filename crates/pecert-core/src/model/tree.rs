//! Tree coordinates (docs/design.md, "Tree coordinates"): `D = [D_T D_C]`, `Tc = (D_TᵀD_T)⁻¹ D_Tᵀ D_C`, `R = [I Tc]`,
//! `L_e = D_TᵀD_T`. All entries are small integers and are computed exactly: column `c` of
//! `Tc` is the signed tree path from the tail of cycle edge `c` to its head.

use super::Graph;

/// Exact tree coordinates for one spanning tree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TreeCoords {
    /// Tree edges (indices into the graph's edges), in the order they are given: row `a` of
    /// `R` and of `L_e` belongs to `tree[a]`.
    pub tree: Vec<usize>,
    /// `r[a][e]`: entry of `R` for tree row `a` and graph edge `e` (original edge order, so
    /// `R W Rᵀ = Σ_e w_e r_e r_eᵀ` with `r_e` the column of edge `e`). Entries are −1, 0, 1.
    pub r: Vec<Vec<i8>>,
    /// `L_e = D_TᵀD_T` (p × p, integers; 2 on the diagonal).
    pub le: Vec<Vec<i32>>,
}

impl TreeCoords {
    /// Tree coordinates for the spanning tree `tree` (checked by the caller with
    /// [`Graph::check_spanning_tree`]).
    pub fn new(graph: &Graph, tree: &[usize]) -> TreeCoords {
        let p = tree.len();
        let paths = TreePaths::new(graph, tree);
        let mut r = vec![vec![0i8; graph.m()]; p];
        for (e, ed) in graph.edges.iter().enumerate() {
            if let Some(a) = tree.iter().position(|&t| t == e) {
                r[a][e] = 1;
                continue;
            }
            // D_T x = e_head − e_tail: walk the tree path tail → head; traversing a tree edge
            // from its tail to its head contributes +1, the other way −1 (telescoping sum).
            for (a, s) in paths.path(ed.tail, ed.head) {
                r[a][e] = s;
            }
        }
        let mut le = vec![vec![0i32; p]; p];
        for a in 0..p {
            for b in 0..p {
                let (ea, eb) = (&graph.edges[tree[a]], &graph.edges[tree[b]]);
                let inc = |v: usize, x: &super::Edge| -> i32 {
                    (v == x.head) as i32 - (v == x.tail) as i32
                };
                le[a][b] = [ea.head, ea.tail]
                    .iter()
                    .map(|&v| inc(v, ea) * inc(v, eb))
                    .sum();
            }
        }
        TreeCoords {
            tree: tree.to_vec(),
            r,
            le,
        }
    }

    /// `p = n − 1`.
    pub fn p(&self) -> usize {
        self.tree.len()
    }
}

/// The paths of a spanning tree (exact, integer data).
pub struct TreePaths {
    /// Per node: (neighbour, tree row, +1 if moving head-ward along the edge), in tree order.
    adj: Vec<Vec<(usize, usize, i8)>>,
}

impl TreePaths {
    /// The adjacency of the spanning tree `tree` (edge indices; row `a` is `tree[a]`).
    pub fn new(graph: &Graph, tree: &[usize]) -> TreePaths {
        let mut adj: Vec<Vec<(usize, usize, i8)>> = vec![Vec::new(); graph.n()];
        for (a, &e) in tree.iter().enumerate() {
            let ed = &graph.edges[e];
            adj[ed.tail].push((ed.head, a, 1));
            adj[ed.head].push((ed.tail, a, -1));
        }
        TreePaths { adj }
    }

    /// The signed tree path from `from` to `to`: (tree row, sign) pairs, listed from the
    /// `to` end; the sign is +1 where the path runs along an edge from its tail to its head.
    pub fn path(&self, from: usize, to: usize) -> Vec<(usize, i8)> {
        let adj = &self.adj;
        let n = adj.len();
        let mut prev: Vec<Option<(usize, usize, i8)>> = vec![None; n];
        let mut seen = vec![false; n];
        let mut stack = vec![from];
        seen[from] = true;
        while let Some(v) = stack.pop() {
            if v == to {
                break;
            }
            for &(u, a, s) in &adj[v] {
                if !seen[u] {
                    seen[u] = true;
                    prev[u] = Some((v, a, s));
                    stack.push(u);
                }
            }
        }
        let mut path = Vec::new();
        let mut v = to;
        while v != from {
            let (u, a, s) = prev[v].expect("spanning tree connects every pair");
            path.push((a, s));
            v = u;
        }
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Edge;

    fn paper_graph() -> Graph {
        let e = |name: &str, h: usize, t: usize| Edge {
            name: name.into(),
            head: h,
            tail: t,
        };
        Graph {
            nodes: (1..=4).map(|i| format!("v{i}")).collect(),
            edges: vec![
                e("e1", 0, 1),
                e("e2", 1, 2),
                e("e3", 2, 3),
                e("e4", 3, 1),
                e("e5", 0, 2),
            ],
        }
    }

    #[test]
    fn r_reconstructs_incidence() {
        // D = D_T R must hold exactly for every edge column.
        let g = paper_graph();
        for tree in [vec![0, 1, 2], vec![2, 3, 4], vec![0, 4, 2]] {
            let tc = TreeCoords::new(&g, &tree);
            for e in 0..g.m() {
                for v in 0..g.n() {
                    let d = |x: &Edge| (v == x.head) as i32 - (v == x.tail) as i32;
                    let lhs = d(&g.edges[e]);
                    let rhs: i32 = (0..tc.p())
                        .map(|a| d(&g.edges[tree[a]]) * tc.r[a][e] as i32)
                        .sum();
                    assert_eq!(lhs, rhs, "tree {tree:?} edge {e} node {v}");
                }
            }
        }
        let tc = TreeCoords::new(&g, &[0, 1, 2]);
        assert_eq!(tc.le, vec![vec![2, -1, 0], vec![-1, 2, -1], vec![0, -1, 2]]);
    }
}
