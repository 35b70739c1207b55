"""The forecast wind a survey flies in: a steady wind (speed, and the direction it blows from, the meteorological
convention: degrees clockwise from north), optionally per altitude band, and its vector in the local frame."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class WindLayer:
    """The wind up to ``up_to`` m above the base (``inf``: every height above the layers below): ``speed`` m/s,
    blowing from ``from_deg`` degrees clockwise from north."""

    up_to: float
    speed: float
    from_deg: float
    exact: tuple[float, float] | None = field(default=None, compare=False)
    """the vector as given (``sim.wind``), kept to the bit"""

    @property
    def vector(self) -> tuple[float, float]:
        """Where the air moves, (east, north) m/s: towards ``from_deg + 180``."""
        if self.exact is not None:
            return self.exact
        a = math.radians(self.from_deg)
        return (-self.speed * math.sin(a), -self.speed * math.cos(a))


@dataclass(frozen=True)
class Wind:
    """A scenario's ``wind:``: its layers, lowest first, the last reaching every height (``up_to`` inf)."""

    layers: tuple[WindLayer, ...]
    from_sim: bool = field(default=False, compare=False)
    """read from the deprecated ``sim.wind``"""

    @classmethod
    def steady(cls, speed: float, from_deg: float) -> Wind:
        """The same wind at every height."""
        return cls((WindLayer(math.inf, float(speed), float(from_deg) % 360.0),))

    @classmethod
    def of_vector(cls, east: float, north: float) -> Wind:
        """The steady wind whose air moves ``(east, north)`` m/s (the simulator-only ``sim.wind``)."""
        speed = math.hypot(east, north)
        source = math.degrees(math.atan2(-east, -north)) % 360.0 if speed > 0 else 0.0
        return cls((WindLayer(math.inf, speed, source, exact=(float(east), float(north))),), from_sim=True)

    def layer(self, altitude: float) -> WindLayer:
        """The layer a UAV at ``altitude`` m above the base flies in."""
        return next(layer for layer in self.layers if altitude <= layer.up_to)

    def at(self, altitude: float) -> tuple[float, float]:
        """The wind vector (east, north) m/s at ``altitude`` m above the base."""
        return self.layer(altitude).vector

    @property
    def calm(self) -> bool:
        return all(layer.speed == 0 for layer in self.layers)
