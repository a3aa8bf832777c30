"""The robots and random states the robot-task and State tests share."""

import numpy as np

from lexsdp_teach.robots import Kinton, PlanarArm
from lexsdp_teach.state import State

ARM = PlanarArm.from_scenario()
KINTON = Kinton.from_data()


def planar_state(rng):
    return State(ARM, rng.uniform(-1.2, 1.2, 4) + [0, 0.8, 0.8, 0], rng.uniform(-1, 1, 4))


def kinton_state(rng):
    q = np.concatenate([rng.uniform(-1, 1, 2), [1.0], rng.uniform(-1.5, 1.5, 7)])
    return State(KINTON, q, rng.uniform(-0.5, 0.5, 10))


def kinton_hover_state(rng):
    """Platform near the origin at 1 m, so that an obstacle under it is near the arm."""
    q = np.concatenate([rng.uniform(-0.02, 0.02, 2), [1.0], rng.uniform(-1.5, 1.5, 7)])
    return State(KINTON, q, rng.uniform(-0.5, 0.5, 10))
