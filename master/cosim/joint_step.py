"""The joint step of the monolithic algorithm: two FMUs as one system in one linearly implicit Euler
step (the JOINT operation). Its algebra is native.c's ``joint_step``, which both executors call
(:class:`master.kernels.JointKernel`); this module binds it to a network's FMUs and turns its
failures into the run's errors.
"""

from __future__ import annotations

import master.kernels as kernels
from master.cosim.network import Network
from master.cosim.schedule import JointStep
from master.errors import RunFailure
from master.fmu.instance import FmuError


class JointStepper:
    """The joint step of one :class:`~master.cosim.schedule.JointStep` on a network's FMUs."""

    def __init__(self, network: Network, joint: JointStep):
        self.network, self.joint = network, joint
        self.sides = [network.names.index(fmu) for fmu in joint.sides]
        addresses = [(*network.instances[fmu].joint_addresses(), index)
                     for fmu, index in zip(joint.sides, self.sides)]
        K, D = (port.buffer for port in joint.law)
        self.kernel = kernels.JointKernel(kernels.library(), addresses, K, D, len(network.names))

    def step(self, t: float, h: float) -> None:
        """The step from t over h (the Python executor's JOINT operation)."""
        done = self.kernel.step(t, h)
        seconds, step_time = self.kernel.seconds, self.network.step_time
        for index in self.sides:
            step_time[self.network.names[index]] += float(seconds[index])
            seconds[index] = 0.0
        if done != 1:
            raise self.error(done, self.kernel.failure, t, h)

    def error(self, done: int, failure: kernels.Failure, t: float,
              h: float) -> FmuError | RunFailure:
        """The error of a joint step that did not succeed (``joint_step``'s answer ``done``: 0 a
        side failed as ``failure`` says, -1 singular), for either executor to raise."""
        if done == 0:
            name = self.network.names[failure.index]
            return self.network.instances[name].failure(f"joint step(t={t:.9g}, h={h:.3g})",
                                                        failure.status)
        return RunFailure(f"the joint step of {' and '.join(self.joint.sides)} is singular at "
                          f"t = {t:.9g} s (a negative stiffness or damping at the coupling?)")
