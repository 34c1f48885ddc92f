"""The proportional navigation (PN) law and the relative kinematics it acts on.

Equation numbers are those of Belkhouche, Rastgoufard and Belkhouche.
"""

from __future__ import annotations

from dataclasses import dataclass

from pbtrack.angles import wrap_to_pi
from pbtrack.kinematics import relative_rates as relative_rates  # (20), where the laws act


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


@dataclass(frozen=True, slots=True)
class LawInput:
    """What a guidance law is given each tick (``law.yaw_rate(law_input)`` gives the yaw
    rate [rad/s]; the speed is the cruise speed)."""

    t: float  # [s]
    los: float  # σ̂ [rad], unwrapped
    los_rate: float  # σ̂̇ [rad/s]
    range: float  # r̂ [m]
    heading: float  # θR, measured [rad]
    speed: float  # vR, the cruise speed [m/s]
    nav_constant: float  # N in force (guidance.N, or a detour's)
    c: float = 0.0  # c in force [rad]
    accel_across: float = 0.0  # the goal's estimated acceleration across the LOS [m/s²] (apn)


# pbtrack's own laws, registered in pbtrack.plugins by name; each is made with the guidance
# section's heading_gain. After heading regulation (32) they steer as follows.


class PnLaw:
    """``pn`` (and the pursuit laws, whose N and c are fixed): the rate form (21) plus the
    heading loop that holds θR = Nσ + c (24)."""

    def __init__(self, heading_gain: float = 5.0) -> None:
        self.heading_gain = heading_gain

    def yaw_rate(self, x: LawInput) -> float:
        wanted = pn_heading(x.nav_constant, x.los, x.c)
        return pn_yaw_rate(x.nav_constant, x.los_rate) + heading_loop(
            self.heading_gain, wanted, x.heading
        )


class PnRateLaw(PnLaw):
    """``pn_rate``: the rate form alone, ωR = Nσ̇ (21)."""

    def yaw_rate(self, x: LawInput) -> float:
        return pn_yaw_rate(x.nav_constant, x.los_rate)


class ApnLaw(PnLaw):
    """``apn``: augmented PN, ωR = Nσ̇ + (N/2) a⊥/vR."""

    def yaw_rate(self, x: LawInput) -> float:
        return pn_yaw_rate(x.nav_constant, x.los_rate) + apn_term(
            x.nav_constant, x.accel_across, x.speed
        )
