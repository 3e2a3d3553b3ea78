"""The paper's system template: Fig. 4's wiring, kept to the FMUs a scenario has."""

from master.paper import topology


def test_fig4_wiring_keeps_only_present_fmus():
    fmus = {"human", "coupling"}
    links = topology.PAPER.connections_among(fmus)
    assert [(l.source, l.target) for l in links] == [
        ("human.hand_pose", "coupling.hand_pose"), ("human.hand_twist", "coupling.hand_twist"),
        ("coupling.F_Hc", "human.F_Hc"), ("coupling.port_stiffness", "human.K_Hc"),
        ("coupling.port_damping", "human.D_Hc")]
    assert [b.force for b in topology.PAPER.bonds_among(fmus)] == ["coupling.F_Hc"]
    assert topology.PAPER.copies_among(fmus) == []
    assert len(topology.PAPER.connections_among(set(topology.ORDER))) == len(topology.CONNECTIONS)
