//! The algebraic-loop search of Gauss-Seidel: a cycle of connections through outputs that
//! depend on the inputs they drive within one step cannot be ordered, so such a system is
//! refused before the run with the cycle named. Feedthrough comes from the model
//! description's ModelStructure (an omitted `dependencies` attribute, or an output missing
//! from Outputs, means every input), narrowed by the system file's `no_feedthrough`.

use crate::system::{Dependencies, System};

/// Looks for a cycle of connections through outputs with direct feedthrough. Nodes are the
/// connected outputs; an edge `a -> b` means `a` drives an input of `b`'s slave that `b`
/// depends on directly. Returns the cycle as text, e.g. `a.y -> b.u, b.z -> a.u`.
pub fn find_algebraic_loop(system: &System) -> Option<String> {
    let depends = |slave: usize, output: u32, input: u32| -> bool {
        match system.instances[slave]
            .feedthrough
            .iter()
            .find(|f| f.output == output)
            .map(|f| &f.dependencies)
        {
            None | Some(Dependencies::All) => true,
            Some(Dependencies::Inputs(inputs)) => inputs.contains(&input),
        }
    };
    let conns = &system.connections;
    // edges[i]: the connections j whose source output depends on the input that i drives.
    let edges: Vec<Vec<usize>> = conns
        .iter()
        .map(|ci| {
            conns
                .iter()
                .enumerate()
                .filter(|(_, cj)| {
                    cj.from.instance == ci.to.instance
                        && depends(cj.from.instance, cj.from.vr, ci.to.vr)
                })
                .map(|(j, _)| j)
                .collect()
        })
        .collect();
    // Depth-first search with colours: 0 unvisited, 1 on the stack, 2 done.
    let mut colour = vec![0u8; conns.len()];
    let mut stack: Vec<usize> = Vec::new();
    fn visit(
        i: usize,
        edges: &[Vec<usize>],
        colour: &mut [u8],
        stack: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        colour[i] = 1;
        stack.push(i);
        for &j in &edges[i] {
            if colour[j] == 1 {
                let start = stack.iter().position(|&s| s == j).unwrap_or(0);
                return Some(stack[start..].to_vec());
            }
            if colour[j] == 0 {
                if let Some(cycle) = visit(j, edges, colour, stack) {
                    return Some(cycle);
                }
            }
        }
        stack.pop();
        colour[i] = 2;
        None
    }
    for i in 0..conns.len() {
        if colour[i] == 0 {
            if let Some(cycle) = visit(i, &edges, &mut colour, &mut stack) {
                return Some(
                    cycle
                        .iter()
                        .map(|&c| format!("{} -> {}", conns[c].from.name, conns[c].to.name))
                        .collect::<Vec<_>>()
                        .join(", "),
                );
            }
        }
    }
    None
}
