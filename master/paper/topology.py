"""The signal flow of the paper's Fig. 4, used wherever a scenario does not state its own.

Kühn et al. (SIMPAR 2018), Fig. 4: the human's hand H_c and the exoskeleton's handle E_c are joined by
the virtual spring-damper of the coupling FMU, which returns a wrench to each side (eq. 12); the process
wrench acts on the exoskeleton's tool tip E_e (eq. 15). Every entry names an FMU instance; an entry whose
FMUs are not all in a scenario is left out, so a scenario without an exoskeleton simply loses its links.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Link:
    """A connection ``source -> target``, both written ``fmu.variable`` (whole vectors)."""

    source: str
    target: str

    @property
    def fmus(self) -> tuple[str, str]:
        return self.source.split(".", 1)[0], self.target.split(".", 1)[0]


@dataclass(frozen=True)
class PowerBond:
    """A force/velocity port: ``force`` is a coupling output, ``velocity`` the receiving side's output.

    The coupling computes the power it delivers as force · velocity with the velocity it was given;
    the receiving side takes in force · velocity with its own velocity and the force it applied:
    ``applied``, its output of the mean wrench over the step (an implicit port changes the wrench
    within the step), or without it the force it was given (its input). The difference between the
    two is the power residual of a non-iterative coupling.
    """

    force: str
    velocity: str
    applied: str | None = None

    @property
    def fmus(self) -> tuple[str, str]:
        return self.force.split(".", 1)[0], self.velocity.split(".", 1)[0]


@dataclass(frozen=True)
class InitialCopy:
    """A value copied once in initialization mode from ``source`` to the parameter ``target``,
    with the Boolean parameter ``enable`` of the target FMU set true so the FMU uses it."""

    source: str
    target: str
    enable: str

    @property
    def fmus(self) -> tuple[str, str]:
        return self.source.split(".", 1)[0], self.target.split(".", 1)[0]


CONNECTIONS: tuple[Link, ...] = (
    Link("human.hand_pose", "coupling.hand_pose"),
    Link("human.hand_twist", "coupling.hand_twist"),
    Link("exoskeleton.handle_pose", "coupling.handle_pose"),
    Link("exoskeleton.handle_twist", "coupling.handle_twist"),
    Link("coupling.F_Hc", "human.F_Hc"),
    Link("coupling.F_Ec", "exoskeleton.F_Ec"),
    # The coupling's stiffness and damping, for the sides' implicit integration of the spring.
    Link("coupling.port_stiffness", "human.K_Hc"),
    Link("coupling.port_damping", "human.D_Hc"),
    Link("coupling.port_stiffness", "exoskeleton.K_Ec"),
    Link("coupling.port_damping", "exoskeleton.D_Ec"),
    # The exoskeleton predicts the hand within a step from its twist (docs/coupling_and_process.md).
    Link("human.hand_twist", "exoskeleton.v_Hc"),
    Link("process.F_Ee", "exoskeleton.F_Ee"),
)

# The two ports of the coupling spring (eq. 12): wrench on the hand H_c, wrench on the handle E_c,
# each side integrating it implicitly and reporting what it applied.
POWER_BONDS: tuple[PowerBond, ...] = (
    PowerBond("coupling.F_Hc", "human.hand_twist", "human.F_Hc_applied"),
    PowerBond("coupling.F_Ec", "exoskeleton.handle_twist", "exoskeleton.F_Ec_applied"),
)

# The exoskeleton starts with its handle at the human hand, so the coupling spring starts relaxed.
INITIAL_COPIES: tuple[InitialCopy, ...] = (
    InitialCopy("human.hand_pose", "exoskeleton.handle_pose_init", "exoskeleton.init_from_handle_pose"),
)

# Gauss-Seidel order of Fig. 4: the human moves first, the coupling is evaluated with its newest hand
# pose, then the exoskeleton follows with the process wrench of the same instant.
ORDER: tuple[str, ...] = ("human", "coupling", "process", "exoskeleton")

# The monolithic algorithm integrates the human and the exoskeleton as one system (the reference of
# the co-simulation), with the coupling spring's linearized law between the hand and the handle.
JOINT: tuple[str, str] = ("human", "exoskeleton")
JOINT_LAW: tuple[str, str] = ("coupling.port_stiffness", "coupling.port_damping")


def present(entries, fmus: set[str]) -> list:
    """The entries whose FMUs are all in ``fmus``."""
    return [entry for entry in entries if set(entry.fmus) <= fmus]
