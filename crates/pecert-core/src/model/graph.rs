//! Agents and oriented edges; incidence, connectivity and spanning trees.

/// An oriented edge `head → tail` (incidence `+1` at the head, `−1` at the tail).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edge {
    pub name: String,
    pub head: usize,
    pub tail: usize,
}

/// `n` agents and `m` oriented edges, in file order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Graph {
    pub nodes: Vec<String>,
    pub edges: Vec<Edge>,
}

impl Graph {
    /// Number of agents `n`.
    pub fn n(&self) -> usize {
        self.nodes.len()
    }

    /// Number of edges `m`.
    pub fn m(&self) -> usize {
        self.edges.len()
    }

    /// Index of the edge called `name`.
    pub fn edge_index(&self, name: &str) -> Option<usize> {
        self.edges.iter().position(|e| e.name == name)
    }

    /// Connected components of the graph restricted to the edges `on` (all edges when `None`),
    /// each a sorted list of node indices; components are ordered by their smallest node.
    pub fn components_with(&self, on: Option<&[usize]>) -> Vec<Vec<usize>> {
        let mut uf = UnionFind::new(self.n());
        match on {
            Some(es) => es.iter().for_each(|&e| {
                uf.union(self.edges[e].head, self.edges[e].tail);
            }),
            None => self.edges.iter().for_each(|e| {
                uf.union(e.head, e.tail);
            }),
        }
        let mut comps: Vec<Vec<usize>> = Vec::new();
        let mut root_of: Vec<Option<usize>> = vec![None; self.n()];
        for v in 0..self.n() {
            let r = uf.find(v);
            match root_of[r] {
                Some(c) => comps[c].push(v),
                None => {
                    root_of[r] = Some(comps.len());
                    comps.push(vec![v]);
                }
            }
        }
        comps
    }

    /// Connected components of the whole graph.
    pub fn components(&self) -> Vec<Vec<usize>> {
        self.components_with(None)
    }

    /// Checks that `tree` (edge indices) is a spanning tree: `n − 1` distinct edges, no cycle.
    /// The error says what is wrong in words a user can act on.
    /// The edge indices of the tree named by `names`, checked to be a spanning tree:
    /// `Err(TreeError::Unknown(k))` when `names[k]` is no edge, `Err(TreeError::NotSpanning(why))`
    /// from [`Graph::check_spanning_tree`].
    pub fn tree_edges(&self, names: &[String]) -> Result<Vec<usize>, TreeError> {
        let idx = names
            .iter()
            .enumerate()
            .map(|(k, n)| self.edge_index(n).ok_or(TreeError::Unknown(k)))
            .collect::<Result<Vec<_>, _>>()?;
        self.check_spanning_tree(&idx)
            .map_err(TreeError::NotSpanning)?;
        Ok(idx)
    }

    pub fn check_spanning_tree(&self, tree: &[usize]) -> Result<(), String> {
        let want = self.n().saturating_sub(1);
        let mut seen = vec![false; self.m()];
        for &e in tree {
            if seen[e] {
                return Err(format!(
                    "edge {} is listed twice",
                    super::error::excerpt(&self.edges[e].name)
                ));
            }
            seen[e] = true;
        }
        if tree.len() != want {
            return Err(format!(
                "a spanning tree of {} nodes has {} edges, this list has {}",
                self.n(),
                want,
                tree.len()
            ));
        }
        let mut uf = UnionFind::new(self.n());
        for &e in tree {
            let Edge { head, tail, .. } = self.edges[e];
            if !uf.union(head, tail) {
                return Err(format!(
                    "edge {} closes a cycle with the edges before it",
                    super::error::excerpt(&self.edges[e].name)
                ));
            }
        }
        Ok(())
    }

    /// A spanning tree of maximum total `weight` (Kruskal; ties broken by file order), or
    /// `None` when the graph is disconnected.
    pub fn max_weight_tree(&self, weight: &[f64]) -> Option<Vec<usize>> {
        let mut order: Vec<usize> = (0..self.m()).collect();
        order.sort_by(|&a, &b| weight[b].total_cmp(&weight[a]).then(a.cmp(&b)));
        let mut uf = UnionFind::new(self.n());
        let mut tree = Vec::with_capacity(self.n().saturating_sub(1));
        for e in order {
            if uf.union(self.edges[e].head, self.edges[e].tail) {
                tree.push(e);
            }
        }
        (tree.len() + 1 == self.n()).then(|| {
            tree.sort_unstable();
            tree
        })
    }
}

/// Disjoint sets with path halving and union by size.
pub struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    pub fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }
    pub fn find(&mut self, mut v: usize) -> usize {
        while self.parent[v] != v {
            self.parent[v] = self.parent[self.parent[v]];
            v = self.parent[v];
        }
        v
    }
    /// Joins the sets of `a` and `b`; false when they were already one set.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (mut ra, mut rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        if self.size[ra] < self.size[rb] {
            std::mem::swap(&mut ra, &mut rb);
        }
        self.parent[rb] = ra;
        self.size[ra] += self.size[rb];
        true
    }
}

/// Why a list of edge names is not a spanning tree ([`Graph::tree_edges`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TreeError {
    /// The name at this position is no edge of the graph.
    Unknown(usize),
    /// The edges exist but do not form a spanning tree (the reason).
    NotSpanning(String),
}
