r"""The families of every formulation in general form, in the paper's notation (for ``BILPSpec.to_latex``).

One entry per (family, equation): the row as the paper writes it, with its index set.  ``V`` is the
reduced node set, ``E`` the elements, ``K`` the horizon, ``N[v]`` the closed and ``N(v)`` the open
neighbourhood, ``S`` the (node, heading) states of the line graph, ``s -> s'`` its arcs.
"""

from __future__ import annotations

#: (family name, equation) -> (LaTeX of the row, index set)
GENERAL_FORM: dict[tuple[str, str], tuple[str, str]] = {
    ("coverage", "(10)"): (r"z_e \leq \sum_{k=1}^{K} \sum_{v \in V} l^k_{ev}\, z_v^k", r"e \in E"),
    ("coverage", "(10')"): (r"z_e \leq \sum_{(s,s',k)} [e \in \mathrm{FOV}_{k+1}(v') \setminus \mathrm{FOV}_k(v)]\, "
                            r"f^k_{ss'} + \sum_{s,k} [e \in \mathrm{FOV}_k(v)]\, b^k_s", r"e \in E"),
    ("one_node_per_step", "(11)"): (r"\sum_{v \in V} z_v^t \leq 1", r"t \in T"),
    ("walk_continues", "(12)"): (r"\sum_{v \in V} z_v^t - \sum_{v \in V} z_v^{t+1} \leq 0", r"t, t+1 \in T"),
    ("adjacency", "(13)"): (r"z_v^t + \sum_{v' \in V} \bar a_{vv'}\, z_{v'}^{t+1} \leq 1", r"v \in V,\ t, t+1 \in T"),
    ("adjacency", "(13')"): (r"z_v^t \leq \sum_{v' \in V} a_{vv'}\, z_{v'}^{t+1}", r"v \in V,\ t, t+1 \in T"),
    ("relocation", "(15)"): (r"\sum_{k=1}^{K} \sum_{v \in V} \bar r_{vk}\, z_v^k = 0", ""),
    ("connecting", "(16)"): (r"z_{v_0}^0 = 1,\quad z_{v_{-1}}^{-1} = 1", ""),
    ("two_waypoints", "(17)"): (r"\sum_{k=1}^{K} \sum_{v \in V} z_v^k \geq 2", ""),
    ("flow_in", "flow"): (r"y^k_{s'} = \sum_{s \to s'} f^{k-1}_{ss'} + b^k_{s'}", r"s' \in S,\ k = 1..K"),
    ("flow_out", "flow"): (r"y^k_s = \sum_{s \to s'} f^k_{ss'}", r"s \in S,\ k = 1..K-1"),
    ("one_walk", "(16)-(17)"): (r"\sum_{s,k} b^k_s = 1", ""),
    ("objective_cutoff", "(cutoff)"): (r"\sum_{e \in E} w_e z_e \geq z^\ast - \varepsilon", ""),
}

#: kinematics (14) depends on the formulation: the printed row and the corrected one
KINEMATICS = {
    "paper": (r"z_v^{t-1} + \sum_{v' \in V} a_{vv'}\, z_{v'}^{t+1} \leq 1", r"v \in V,\ t-1, t+1 \in T"),
    "corrected": (r"z_v^{t-1} + \sum_{v' \in N[v]} z_{v'}^{t+1} \leq 1", r"v \in V,\ t-1, t+1 \in T"),
}

OBJECTIVE = r"\max \sum_{e \in E} w_e\, z_e"


def general_form(formulation: str, name: str, equation: str) -> tuple[str, str] | None:
    if name == "kinematics":
        return KINEMATICS["paper" if formulation == "paper" else "corrected"]
    return GENERAL_FORM.get((name, equation))
