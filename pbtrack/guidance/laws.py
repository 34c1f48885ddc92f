"""The proportional navigation (PN) law and the relative kinematics it acts on.

Equation numbers are those of Belkhouche, Rastgoufard and Belkhouche.
"""

from __future__ import annotations

import math

from pbtrack.angles import wrap_to_pi


def relative_rates(
    range_: float,
    los: float,
    goal_speed: float,
    goal_heading: float,
    robot_speed: float,
    robot_heading: float,
) -> tuple[float, float]:
    """Range rate [m/s] and LOS rate [rad/s] of the goal seen from the robot. (20)

    ``ṙ = vG cos(θG − σ) − vR cos(θR − σ)`` and ``r σ̇ = vG sin(θG − σ) − vR sin(θR − σ)``.
    """
    if range_ <= 0.0:
        raise ValueError("the LOS rate is undefined at zero range")
    range_rate = goal_speed * math.cos(goal_heading - los) - robot_speed * math.cos(
        robot_heading - los
    )
    los_rate = (
        goal_speed * math.sin(goal_heading - los) - robot_speed * math.sin(robot_heading - los)
    ) / range_
    return range_rate, los_rate


def pn_heading(nav_constant: float, los: float, c: float) -> float:
    """Heading commanded by PN in integrated form, ``θR = N σ + c`` [rad]. (24)"""
    return nav_constant * los + c


def heading_loop(gain: float, wanted: float, heading: float) -> float:
    """The yaw rate [rad/s] that turns ``heading`` toward ``wanted`` [rad], the short way,
    at ``gain`` [1/s]: every heading command is held by this one loop."""
    return gain * wrap_to_pi(wanted - heading)


def pn_yaw_rate(nav_constant: float, los_rate: float) -> float:
    """Yaw rate commanded by PN in rate form, ``ωR = N σ̇`` [rad/s]. (21)"""
    return nav_constant * los_rate


def apn_term(nav_constant: float, accel_across: float, robot_speed: float) -> float:
    """Augmented PN's addition to the yaw rate, ``(N/2) a⊥ / vR`` [rad/s]: half the goal's
    acceleration across the LOS a⊥ [m/s²], times N, as a turn rate at speed vR [m/s]."""
    return 0.5 * nav_constant * accel_across / robot_speed


def c_from_initial_state(robot_heading0: float, nav_constant: float, los0: float) -> float:
    """The c that lets PN start without heading regulation, ``c = θR(t0) − N σ(t0)``. (23)"""
    return robot_heading0 - nav_constant * los0


def smooth_switch_c(n_old: float, c_old: float, n_new: float, los: float) -> float:
    """New ``c`` that keeps the heading continuous when N changes at LOS angle σ. (42)

    ``N1 σ + c1 = N2 σ + c2``, so ``c2 = c1 + (N1 − N2) σ``.
    """
    return c_old + (n_old - n_new) * los
