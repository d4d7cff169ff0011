"""The model's parameters: one frozen object, checked when it is made.

Defaults are those of ``MODEL.md`` ("Default parameters"); the paper itself gives no link lengths,
masses or stance time. Names are the same in code, on the command line and in every file.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..errors import shorten

PROFILES = ("paper", "zero-force")

#: The paper's two initial configurations (Sec. III-A), joint angles from the +x axis in rad.
CONFIGURATIONS = {
    "config1": {"phi1": math.pi / 3 - 0.1, "phi2": math.pi, "phi3": 0.0},
    "config2": {"phi1": math.pi / 3 + 0.02, "phi2": math.pi, "phi3": 0.0},
}

#: Most RK4 steps a stance may take (dt >= Ts / 1e5): beyond, one jump would run for minutes.
MAX_STANCE_STEPS = 1e5

LENGTHS = ("l0", "l1", "l2", "l3")
MASSES = ("m0", "m1", "m2", "m3")
INERTIAS = ("I0", "I1", "I2", "I3")

#: Largest magnitude of each value, in its unit: beyond, the value is a typing slip, not a robot, and
#: derived quantities (inertias m l^2 / 12, the gap polynomials' kappa d0 / Tf^4) overflow.
#: A link up to 100 m and a mass up to 1e4 kg (a hundred times any legged robot built), hence an
#: inertia up to 1e4 * 100^2 kg m^2; g up to 1e3 m/s^2 (a hundred Earths); a stance up to 10 s;
#: an angle up to one turn either way (every configuration has its angles in [-2 pi, 2 pi]). The gap
#: ratios are bounded by the geometry: the CoM-foot gap at the apex is kappa times the gap at takeoff
#: and no gap exceeds the leg's reach l1 + l2 + l3, so |kappa| > 100 asks for a takeoff gap under a
#: hundredth of the reach (1.6 cm for the default links: a leg folded flat). Every value up to these
#: bounds ends in a result or a JumpError, never an overflow (``tests/test_hostile.py``); with the
#: default links already kappa_y = 1.5 or g = 1e3 gives a JumpError (``python -m biped jump --set ...``).
LIMITS = {
    **dict.fromkeys(LENGTHS, 100.0),  # m
    **dict.fromkeys(MASSES, 1e4),  # kg
    **dict.fromkeys(INERTIAS, 1e8),  # kg m^2
    "g": 1e3,  # m/s^2
    "Ts": 10.0,  # s
    "dt": 10.0,  # s (and dt <= Ts)
    "kappa_y": 100.0,
    "kappa_x": 100.0,
    **dict.fromkeys(("phi1", "phi2", "phi3"), 2 * math.pi),  # rad
}
UNITS = {**dict.fromkeys(LENGTHS, "m"), **dict.fromkeys(MASSES, "kg"), **dict.fromkeys(INERTIAS, "kg m^2"),
         "g": "m/s^2", "Ts": "s", "dt": "s", "kappa_y": "", "kappa_x": "",
         **dict.fromkeys(("phi1", "phi2", "phi3"), "rad")}


@dataclass(frozen=True)
class Parameters:
    """Every parameter of one jump.

    Lengths in m, masses in kg, inertias in kg m^2 about each link's centre of mass (uniform bars,
    ``I_i = m_i l_i**2 / 12``, unless given), ``g`` in m/s^2, times in s, angles in rad.
    ``profile`` names the vertical CoM acceleration of the stance (eq. 12): ``"paper"`` or
    ``"zero-force"`` (see :mod:`biped.model.profiles`). ``kappa_y``/``kappa_x`` are the gap ratios at the
    apex of the flight (MODEL.md, flight phase). ``dt`` is the largest RK4 step; ``tol`` the largest
    step-doubling error estimate a jump may have (:mod:`biped.engine.jump`), halving dt until it holds.
    """

    l0: float = 0.2  # m, foot (flat bar centred on the ankle)
    l1: float = 0.5  # m, shank
    l2: float = 0.5  # m, thigh
    l3: float = 0.6  # m, torso
    m0: float = 1.0  # kg, foot
    m1: float = 3.0  # kg, shank
    m2: float = 5.0  # kg, thigh
    m3: float = 20.0  # kg, torso
    I0: float | None = None  # kg m^2, derived m0 l0^2 / 12 unless given
    I1: float | None = None
    I2: float | None = None
    I3: float | None = None
    g: float = 9.81  # m/s^2
    Ts: float = 0.203  # s, stance time
    profile: str = "paper"
    kappa_y: float = 0.8  # vertical gap at the apex / at takeoff
    kappa_x: float = 1.0  # horizontal gap at the apex / at takeoff
    dt: float = 1e-3  # s, largest RK4 step
    tol: float = 1e-6  # m and rad (relative above 1): largest accepted integration error estimate
    phi1: float = CONFIGURATIONS["config1"]["phi1"]  # rad, shank, initial
    phi2: float = CONFIGURATIONS["config1"]["phi2"]  # rad, thigh, initial
    phi3: float = CONFIGURATIONS["config1"]["phi3"]  # rad, torso, initial

    def __post_init__(self):
        for name in LENGTHS + MASSES + ("g", "Ts", "dt", "tol"):
            object.__setattr__(self, name, _check_positive(name, getattr(self, name)))
        for name, (mass, length) in zip(INERTIAS, zip(MASSES, LENGTHS)):
            value = getattr(self, name)
            if value is None:
                value = getattr(self, mass) * getattr(self, length) ** 2 / 12.0
                if not value > 0.0:  # a tiny mass times a tiny length squared underflows
                    raise ValueError(f"{name}: the derived {mass} {length}^2 / 12 = {value!r} kg m^2 "
                                     f"underflows; give {name} or larger {mass}, {length}")
                object.__setattr__(self, name, value)
            else:
                object.__setattr__(self, name, _check_positive(name, value))
        for name in ("kappa_y", "kappa_x", "phi1", "phi2", "phi3"):
            object.__setattr__(self, name, _check_finite(name, getattr(self, name)))
        if not isinstance(self.profile, str) or self.profile not in PROFILES:
            raise ValueError(f"profile: unknown profile {shorten(repr(self.profile))}; "
                             f"expected one of {', '.join(PROFILES)}")
        if self.dt > self.Ts:
            raise ValueError(f"dt: {self.dt!r} s is larger than the stance time Ts = {self.Ts!r} s")
        if self.Ts / self.dt > MAX_STANCE_STEPS:
            raise ValueError(f"dt: {self.dt!r} s is too small: the stance alone would take {self.Ts / self.dt:.3g} "
                             f"RK4 steps (at most {MAX_STANCE_STEPS:g})")

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Every parameter name, in file order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_dict(cls, values: dict) -> "Parameters":
        """Make parameters from a mapping; an unknown name raises ``ValueError`` naming it."""
        unknown = sorted(set(values) - set(cls.names()))
        if unknown:
            raise ValueError(f"{unknown[0]}: unknown parameter (known: {' '.join(cls.names())})")
        return cls(**values)

    @classmethod
    def configuration(cls, name: str | int, **changes) -> "Parameters":
        """The paper's initial configuration ``name`` (``"config1"``, ``"config2"``, 1 or 2)."""
        key = f"config{name}" if isinstance(name, int) or str(name).isdigit() else str(name)
        if key not in CONFIGURATIONS:
            raise ValueError(f"config: unknown configuration {name!r}; expected one of {', '.join(CONFIGURATIONS)}")
        return cls.from_dict({**CONFIGURATIONS[key], **changes})

    def replace(self, **changes) -> "Parameters":
        """A copy with some values changed (checked like a new object).

        Inertias that were derived from mass and length are derived again from the new values.
        """
        values = self.as_dict()
        for name, mass, length in zip(INERTIAS, MASSES, LENGTHS):
            derived = getattr(self, mass) * getattr(self, length) ** 2 / 12.0
            if name not in changes and values[name] == derived:
                values[name] = None
        values.update(changes)
        return type(self).from_dict(values)

    def as_dict(self) -> dict:
        """Every parameter by name, derived inertias included (plain floats and str)."""
        return {name: getattr(self, name) for name in self.names()}

    # -- derived values -----------------------------------------------------------------------
    @property
    def lengths(self) -> tuple[float, float, float, float]:
        return (self.l0, self.l1, self.l2, self.l3)

    @property
    def masses(self) -> tuple[float, float, float, float]:
        return (self.m0, self.m1, self.m2, self.m3)

    @property
    def inertias(self) -> tuple[float, float, float, float]:
        return (self.I0, self.I1, self.I2, self.I3)

    @property
    def total_mass(self) -> float:
        """m = m0 + m1 + m2 + m3, kg."""
        return sum(self.masses)

    @property
    def initial_angles(self) -> tuple[float, float, float]:
        return (self.phi1, self.phi2, self.phi3)

    @property
    def model_constants(self) -> tuple[float, ...]:
        """(l0..l3, m0..m3, I0..I3, g): the constants every generated function takes."""
        return self.lengths + self.masses + self.inertias + (self.g,)


def _check_finite(name, value) -> float:
    """``value`` as a float, finite and within ``LIMITS[name]`` in magnitude; else ``ValueError``."""
    if isinstance(value, bool):
        raise ValueError(f"{name}: {shorten(repr(value))} is not a number")
    if not isinstance(value, (int, float)):
        try:
            value = float(value)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"{name}: {shorten(repr(value))} is not a number") from None
    try:
        value = float(value)
    except OverflowError:  # an int beyond any float
        raise ValueError(f"{name}: {shorten(str(value))} is too large") from None
    if not math.isfinite(value):
        raise ValueError(f"{name}: {value!r} is not finite")
    limit = LIMITS.get(name)
    if limit is not None and abs(value) > limit:
        unit = f" {UNITS[name]}" if UNITS[name] else ""
        raise ValueError(f"{name}: {value!r}{unit} is too large in magnitude (at most {limit:g}{unit})")
    return value


def _check_positive(name, value):
    number = _check_finite(name, value)
    if number <= 0.0:
        raise ValueError(f"{name}: {value!r} must be positive")
    return number
