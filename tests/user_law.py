"""A user's guidance law for the tests: PN in rate form, ωR = N σ̇ (21), written again."""


class RatePN:
    def __init__(self, scale: float = 1.0) -> None:
        self.scale = scale

    def yaw_rate(self, law_input):
        return self.scale * law_input.nav_constant * law_input.los_rate


def make(scale: float = 1.0) -> RatePN:
    return RatePN(scale)


def no_yaw_rate():
    return object()
