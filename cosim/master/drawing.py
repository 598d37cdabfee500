"""Drawings of the connection graph: Graphviz DOT text, or a PNG with matplotlib."""

from __future__ import annotations

from pathlib import Path

import networkx as nx

from cosim.errors import UserError
from cosim.master.plan import Plan


def to_dot(plan: Plan) -> str:
    step = plan.spec.experiment.step
    lines = [f'digraph "{plan.spec.name}" {{', "  rankdir=LR;", "  node [shape=box];"]
    for name in plan.graph.nodes:
        every = plan.decimation.get(name, 1) * step
        fmu = plan.infos[name].path.name if name in plan.infos else "?"
        lines.append(f'  "{name}" [label="{name}\\n{fmu}\\nevery {every:g} s"];')
    for u, v, data in plan.graph.edges(data=True):
        label = "\\n".join(c.split(" -> ")[0].split(".", 1)[1] + " -> " +
                           c.split(" -> ")[1].split(".", 1)[1] for c in data["connections"])
        lines.append(f'  "{u}" -> "{v}" [label="{label}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def draw_graph(plan: Plan, out: Path) -> None:
    if out.suffix == ".dot":
        out.write_text(to_dot(plan), encoding="utf-8")
        return
    if out.suffix != ".png":
        raise UserError(f"{out}: graph output must end in .png or .dot")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise UserError("drawing a PNG needs matplotlib: pip install 'elevator-cosim[figures]'"
                         " (or write .dot)") from None
    g = plan.graph
    pos = nx.circular_layout(g) if len(g) > 2 else nx.spring_layout(g, seed=1)
    fig, ax = plt.subplots(figsize=(8, 6))
    step = plan.spec.experiment.step
    labels = {n: f"{n}\nevery {plan.decimation[n] * step:g} s" for n in g.nodes}
    nx.draw_networkx_nodes(g, pos, ax=ax, node_shape="s", node_size=3000, node_color="#dde7f5")
    nx.draw_networkx_labels(g, pos, labels, ax=ax, font_size=9)
    nx.draw_networkx_edges(g, pos, ax=ax, arrows=True, arrowsize=18, node_size=3000,
                           connectionstyle="arc3,rad=0.12")
    edge_labels = {(u, v): "\n".join(c.split(" -> ")[0].split(".", 1)[1] for c in d["connections"])
                   for u, v, d in g.edges(data=True)}
    nx.draw_networkx_edge_labels(g, pos, edge_labels, ax=ax, font_size=7,
                                 connectionstyle="arc3,rad=0.12")
    ax.set_title(f"{plan.spec.name}: connection graph ({plan.spec.experiment.algorithm})")
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
