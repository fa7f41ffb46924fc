//! The exchange (and stepping) order of the components, from the declared direct dependencies
//! of their outputs on their inputs.

use slabtrack_fmi_import::Causality;

use crate::exchange::{Link, Node};
use crate::{Algorithm, CosimError, MasterHooks};

/// Topological order of the components for the exchange: an edge A → B when A feeds B and B's
/// connected outputs depend directly on that input. Ties keep document order. A loop whose
/// every edge is a *declared* dependency (ModelStructure lists the input) is an algebraic loop
/// the explicit algorithms cannot satisfy: an error under `jacobi` and `gauss-seidel`, solved
/// by `iterative`. Components on a loop that needs an undeclared dependency (the FMI default,
/// which may not be real) are appended in document order with a warning.
pub(crate) fn exchange_order(
    nodes: &[Node],
    links: &[Link],
    algorithm: Algorithm,
    hooks: &dyn MasterHooks,
) -> Result<Vec<usize>, CosimError> {
    let n = nodes.len();
    // (edge, declared): declared when every dependency that makes it is declared.
    let mut edges: Vec<Vec<(usize, bool)>> = vec![Vec::new(); n];
    for link in links {
        let dst = &nodes[link.dst];
        let md = dst.inst.model_description();
        let input = md
            .variables
            .iter()
            .position(|v| v.vr == dst.in_vrs[link.dst_slot] && v.causality == Causality::Input);
        let mut depends = false;
        let mut declared = false;
        if let Some(i) = input {
            for &ovr in &dst.out_vrs {
                let Some(o) = md
                    .variables
                    .iter()
                    .position(|v| v.vr == ovr && v.causality == Causality::Output)
                else {
                    continue;
                };
                match md.declared_dependency(o, i) {
                    Some(true) => {
                        depends = true;
                        declared = true;
                    }
                    Some(false) => {}
                    None => depends = true,
                }
            }
        }
        if !depends {
            continue;
        }
        match edges[link.src].iter_mut().find(|(d, _)| *d == link.dst) {
            Some(e) => e.1 |= declared,
            None => edges[link.src].push((link.dst, declared)),
        }
    }
    if algorithm != Algorithm::Iterative
        && let Some(cycle) = declared_cycle(&edges)
    {
        let names: Vec<&str> = cycle.iter().map(|&c| nodes[c].inst.name()).collect();
        return Err(CosimError::AlgebraicLoop {
            components: names.join(" -> "),
            algorithm: algorithm.as_str(),
        });
    }
    let mut indegree = vec![0usize; n];
    for (src, list) in edges.iter().enumerate() {
        for &(d, _) in list {
            if d != src {
                indegree[d] += 1;
            }
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut done = vec![false; n];
    while order.len() < n {
        let Some(next) = (0..n).find(|&c| !done[c] && indegree[c] == 0) else {
            let rest: Vec<usize> = (0..n).filter(|&c| !done[c]).collect();
            let names: Vec<&str> = rest.iter().map(|&c| nodes[c].inst.name()).collect();
            hooks.warning(&format!(
                "algebraic loop through {}: the explicit exchange is not exact there \
                 (use --algorithm iterative)",
                names.join(", ")
            ));
            order.extend(rest);
            break;
        };
        done[next] = true;
        order.push(next);
        for &(d, _) in &edges[next] {
            if d != next {
                indegree[d] -= 1;
            }
        }
    }
    Ok(order)
}

/// A cycle (components in order, the first repeated at the end) among the declared edges,
/// self-loops included, if there is one.
fn declared_cycle(edges: &[Vec<(usize, bool)>]) -> Option<Vec<usize>> {
    let n = edges.len();
    // Depth-first search with colours: 0 new, 1 on the path, 2 done.
    let mut colour = vec![0u8; n];
    let mut path = Vec::new();
    fn visit(
        c: usize,
        edges: &[Vec<(usize, bool)>],
        colour: &mut [u8],
        path: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        colour[c] = 1;
        path.push(c);
        for &(d, declared) in &edges[c] {
            if !declared {
                continue;
            }
            if colour[d] == 1 {
                let start = path.iter().position(|&p| p == d).expect("on the path");
                let mut cycle = path[start..].to_vec();
                cycle.push(d);
                return Some(cycle);
            }
            if colour[d] == 0
                && let Some(cycle) = visit(d, edges, colour, path)
            {
                return Some(cycle);
            }
        }
        path.pop();
        colour[c] = 2;
        None
    }
    (0..n).find_map(|c| {
        if colour[c] == 0 {
            visit(c, edges, &mut colour, &mut path)
        } else {
            None
        }
    })
}
