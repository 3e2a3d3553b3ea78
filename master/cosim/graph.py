"""The connection graph of a system: the order FMUs step in and the order their inputs are set in.

Nodes are FMU instances, edges (source, target) pairs of FMUs joined by a connection; a feedthrough
FMU is one with a connected output that depends directly on its inputs.
"""

from __future__ import annotations


def derive_order(names: list[str], edges: set[tuple[str, str]], feedthrough: set[str]) -> list[str]:
    """A Gauss-Seidel order from the connection graph.

    ``names`` come ranked (a template's order first, then as declared); ``edges`` are (source, target)
    FMU pairs; ``feedthrough`` the FMUs whose outputs depend directly on their inputs. FMUs without
    connected inputs (pure sources) go first, the other FMUs whose outputs depend
    only on their state follow in rank, and each feedthrough FMU comes right after the first FMU
    that feeds it, so it is evaluated with that FMU's newest outputs.
    """
    fed = {target for _, target in edges}
    pending = [n for n in names if n in fed and n in feedthrough]
    order: list[str] = []

    def place(fmu: str) -> None:
        order.append(fmu)
        for follower in [f for f in pending if (fmu, f) in edges]:
            if follower in pending:
                pending.remove(follower)
                place(follower)

    for fmu in [n for n in names if n not in fed] + [n for n in names if n in fed and n not in feedthrough]:
        place(fmu)
    return order + pending


class AlgebraicLoop(ValueError):
    """Feedthrough FMUs feeding each other in a circle; ``fmus`` the circle, first FMU repeated."""

    def __init__(self, fmus: tuple[str, ...]):
        super().__init__(f"algebraic loop through direct feedthrough: {' -> '.join(fmus)}")
        self.fmus = fmus


def exchange_order(names: list[str], edges: set[tuple[str, str]], feedthrough: set[str]) -> list[str]:
    """FMUs in an order where each feedthrough FMU follows the feedthrough FMUs feeding it.

    Exchanging in this order gives every feedthrough FMU its inputs before its outputs are read.
    Raises :class:`AlgebraicLoop` where feedthrough FMUs feed each other in a circle.
    """
    order: list[str] = []

    def visit(fmu: str, path: tuple[str, ...]) -> None:
        if fmu in order:
            return
        if fmu in path:
            raise AlgebraicLoop((*path[path.index(fmu):], fmu))
        for source in names:
            if source in feedthrough and (source, fmu) in edges:
                visit(source, (*path, fmu))
        order.append(fmu)

    for fmu in names:
        if fmu in feedthrough:
            visit(fmu, ())
    return order + [n for n in names if n not in feedthrough]
