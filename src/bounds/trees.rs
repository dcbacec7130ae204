//! Spanning trees of a graph, for the `paper_best` search: their number (Kirchhoff's
//! matrix-tree theorem, in floating point), all of them (exact enumeration with a cap), and the
//! path between two nodes in one tree (for edge swaps).

use crate::model::Graph;

/// The number of spanning trees by Kirchhoff's matrix-tree theorem: the determinant of the
/// Laplacian with node 0's row and column removed (LU with partial pivoting, `f64`; `+∞`
/// when it overflows). Parallel edges count separately.
pub fn spanning_tree_count(graph: &Graph) -> f64 {
    let n = graph.n();
    if n <= 1 {
        return 1.0;
    }
    let d = n - 1;
    let mut a = vec![0.0f64; d * d];
    for e in &graph.edges {
        let (h, t) = (e.head, e.tail);
        if h == t {
            continue;
        }
        for (u, v) in [(h, t), (t, h)] {
            if u > 0 {
                a[(u - 1) * d + (u - 1)] += 1.0;
                if v > 0 {
                    a[(u - 1) * d + (v - 1)] -= 1.0;
                }
            }
        }
    }
    let scale = a.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let mut log_det = 0.0f64;
    for c in 0..d {
        let piv = (c..d)
            .max_by(|&i, &j| a[i * d + c].abs().total_cmp(&a[j * d + c].abs()))
            .expect("non-empty");
        let pv = a[piv * d + c];
        if pv.abs() <= 1e-9 * scale {
            // Schur complements of a Laplacian are Laplacians: a connected graph's pivots are
            // effective degrees (≥ 1/n); a pivot at rounding level means a disconnected graph.
            return 0.0;
        }
        if piv != c {
            for k in 0..d {
                a.swap(c * d + k, piv * d + k);
            }
        }
        log_det += pv.abs().ln();
        for i in c + 1..d {
            let f = a[i * d + c] / pv;
            if f != 0.0 {
                for k in c..d {
                    a[i * d + k] -= f * a[c * d + k];
                }
            }
        }
    }
    log_det.exp()
}

/// All spanning trees (edge indices ascending, trees in lexicographic order), or `None` when
/// there are more than `cap`. Backtracking over the edges in order: include an edge that
/// joins two components, exclude it only if the edges left can still span.
pub fn enumerate_spanning_trees(graph: &Graph, cap: usize) -> Option<Vec<Vec<usize>>> {
    let n = graph.n();
    let mut out = Vec::new();
    let mut comp: Vec<usize> = (0..n).collect();
    let mut chosen = Vec::with_capacity(n.saturating_sub(1));
    let ok = enum_rec(graph, 0, &mut comp, &mut chosen, &mut out, cap);
    ok.then_some(out)
}

fn enum_rec(
    g: &Graph,
    e: usize,
    comp: &mut Vec<usize>,
    chosen: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
    cap: usize,
) -> bool {
    let n = g.n();
    if chosen.len() + 1 == n {
        if out.len() == cap {
            return false;
        }
        out.push(chosen.clone());
        return true;
    }
    if e == g.m() || chosen.len() + (g.m() - e) + 1 < n {
        return true;
    }
    let (h, t) = (g.edges[e].head, g.edges[e].tail);
    // Include e.
    if comp[h] != comp[t] {
        let saved = comp.clone();
        let (from, to) = (comp[t], comp[h]);
        comp.iter_mut()
            .filter(|c| **c == from)
            .for_each(|c| *c = to);
        chosen.push(e);
        let ok = enum_rec(g, e + 1, comp, chosen, out, cap);
        chosen.pop();
        *comp = saved;
        if !ok {
            return false;
        }
    }
    // Exclude e: the chosen edges and edges e+1.. must still connect the graph.
    let mut uf = crate::model::graph::UnionFind::new(n);
    let mut parts = n;
    for &c in chosen.iter() {
        if uf.union(g.edges[c].head, g.edges[c].tail) {
            parts -= 1;
        }
    }
    for x in &g.edges[e + 1..] {
        if uf.union(x.head, x.tail) {
            parts -= 1;
        }
    }
    if parts == 1 {
        return enum_rec(g, e + 1, comp, chosen, out, cap);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Edge;

    fn graph(n: usize, edges: &[(usize, usize)]) -> Graph {
        Graph {
            nodes: (0..n).map(|i| format!("v{i}")).collect(),
            edges: edges
                .iter()
                .enumerate()
                .map(|(i, &(h, t))| Edge {
                    name: format!("e{}", i + 1),
                    head: h,
                    tail: t,
                })
                .collect(),
        }
    }

    #[test]
    fn kirchhoff_matches_enumeration() {
        // The paper graph: 8 spanning trees.
        let g = graph(4, &[(0, 1), (1, 2), (2, 3), (3, 1), (0, 2)]);
        assert!((spanning_tree_count(&g) - 8.0).abs() < 1e-9);
        let trees = enumerate_spanning_trees(&g, 100).unwrap();
        assert_eq!(trees.len(), 8);
        for t in &trees {
            g.check_spanning_tree(t).unwrap();
        }
        // K_5: 5^3 = 125; cap below the count refuses.
        let k5: Vec<(usize, usize)> = (0..5)
            .flat_map(|a| (a + 1..5).map(move |b| (a, b)))
            .collect();
        let g5 = graph(5, &k5);
        assert!((spanning_tree_count(&g5) - 125.0).abs() < 1e-9);
        assert_eq!(enumerate_spanning_trees(&g5, 1000).unwrap().len(), 125);
        assert!(enumerate_spanning_trees(&g5, 124).is_none());
        // Parallel edges count separately; a disconnected graph has none.
        let gp = graph(2, &[(0, 1), (1, 0)]);
        assert!((spanning_tree_count(&gp) - 2.0).abs() < 1e-12);
        assert_eq!(enumerate_spanning_trees(&gp, 10).unwrap().len(), 2);
        // A path (pivots down to 1/(n−1)) and a cycle.
        let path: Vec<(usize, usize)> = (0..11).map(|i| (i, i + 1)).collect();
        assert!((spanning_tree_count(&graph(12, &path)) - 1.0).abs() < 1e-9);
        let cycle: Vec<(usize, usize)> = (0..7).map(|i| (i, (i + 1) % 7)).collect();
        assert!((spanning_tree_count(&graph(7, &cycle)) - 7.0).abs() < 1e-9);
        assert_eq!(
            enumerate_spanning_trees(&graph(7, &cycle), 10)
                .unwrap()
                .len(),
            7
        );
        let gd = graph(3, &[(0, 1)]);
        assert_eq!(spanning_tree_count(&gd), 0.0);
        assert!(enumerate_spanning_trees(&gd, 10).unwrap().is_empty());
    }
}
