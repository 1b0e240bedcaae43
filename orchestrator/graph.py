"""Dependency analysis of a coupled system from the FMUs' ModelStructure.

Two graphs matter to the master:

* the variable graph: a connection goes from an output to an input, and inside a
  component an output depends on the inputs ModelStructure/Outputs names (direct
  feedthrough). A cycle in it is an algebraic loop: values at a communication point
  cannot be propagated in one pass and must be iterated;
* the component graph: A -> B when an output of A feeds an input of B. Gauss-Seidel
  steps components in a topological order of its strongly connected components.

Both use Tarjan's algorithm (iterative, so large systems do not hit the recursion limit).
"""

from __future__ import annotations

from collections import defaultdict
from typing import Hashable, Iterable, Mapping

from .system import System


def strongly_connected(nodes: Iterable[Hashable], edges: Mapping) -> list[list]:
    """Tarjan's strongly connected components, in reverse topological order of the condensation.

    ``edges[n]`` lists the successors of ``n``; components come out sinks first.
    """
    index: dict = {}
    low: dict = {}
    on_stack: set = set()
    stack: list = []
    result: list[list] = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(edges.get(root, ())))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, successors = work[-1]
            advanced = False
            for successor in successors:
                if successor not in index:
                    index[successor] = low[successor] = counter
                    counter += 1
                    stack.append(successor)
                    on_stack.add(successor)
                    work.append((successor, iter(edges.get(successor, ()))))
                    advanced = True
                    break
                if successor in on_stack:
                    low[node] = min(low[node], index[successor])
            if advanced:
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                result.append(component)
    return result


def _is_cycle(component: list, edges: Mapping) -> bool:
    return len(component) > 1 or component[0] in edges.get(component[0], ())


def algebraic_loops(system: System, feedthrough: Mapping[str, Mapping[str, set[str]]]) -> list[list[str]]:
    """Algebraic loops as lists of ``component.variable`` names (empty when there are none).

    ``feedthrough[component][output]`` is the set of inputs the output depends on directly.
    """
    edges: dict[tuple, set[tuple]] = defaultdict(set)
    for c in system.connections:
        edges[(c.start_component, c.start_connector)].add((c.end_component, c.end_connector))
    for component, outputs in feedthrough.items():
        for output, inputs in outputs.items():
            for name in inputs:
                edges[(component, name)].add((component, output))
    nodes = sorted(set(edges) | {n for targets in edges.values() for n in targets})
    loops = [sorted(f"{a}.{b}" for a, b in group)
             for group in strongly_connected(nodes, edges) if _is_cycle(group, edges)]
    return sorted(loops)


def component_graph(system: System) -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {name: set() for name in system.components}
    for c in system.connections:
        if c.start_component != c.end_component:
            edges[c.start_component].add(c.end_component)
    return edges


def gauss_seidel_order(system: System) -> list[str]:
    """Components ordered so that, outside feedback loops, each steps after those feeding it.

    Inside a feedback loop (a strongly connected group) the component with the fewest
    inputs from not-yet-ordered members of the group goes first, ties in declaration order.
    """
    edges = component_graph(system)
    declared = list(system.components)
    position = {name: i for i, name in enumerate(declared)}
    feeders: dict[str, set[str]] = {name: set() for name in declared}
    for source, targets in edges.items():
        for target in targets:
            feeders[target].add(source)
    order: list[str] = []
    for group in reversed(strongly_connected(declared, edges)):
        pending = list(group)   # min() below breaks ties by position already
        while pending:
            best = min(pending, key=lambda n: (len(feeders[n] & set(pending)), position[n]))
            order.append(best)
            pending.remove(best)
    return order
