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
#: The general planar body (MODEL.md, "The general body"): per link its CoM's fraction along the link and
#: offset across it, the ankle's height above the sole and the sole's extent behind and ahead of the ankle.
COM_FRACTIONS = ("com0", "com1", "com2", "com3")
COM_OFFSETS = ("perp0", "perp1", "perp2", "perp3")
SOLE = ("heel", "toe")
BODY = COM_FRACTIONS + COM_OFFSETS + ("ankle_height",) + SOLE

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
    # a CoM up to ten link lengths beyond either joint, offsets and the foot's extent like a length
    **dict.fromkeys(COM_FRACTIONS, 10.0),  # 1
    **dict.fromkeys(COM_OFFSETS + ("ankle_height",) + SOLE, 100.0),  # m
}
UNITS = {**dict.fromkeys(LENGTHS, "m"), **dict.fromkeys(MASSES, "kg"), **dict.fromkeys(INERTIAS, "kg m^2"),
         "g": "m/s^2", "Ts": "s", "dt": "s", "kappa_y": "", "kappa_x": "",
         **dict.fromkeys(("phi1", "phi2", "phi3"), "rad"), **dict.fromkeys(COM_FRACTIONS, ""),
         **dict.fromkeys(COM_OFFSETS + ("ankle_height",) + SOLE, "m")}


@dataclass(frozen=True)
class Parameters:
    """Every parameter of one jump.

    Lengths in m, masses in kg, inertias in kg m^2 about each link's centre of mass (uniform bars,
    ``I_i = m_i l_i**2 / 12``, unless given), ``g`` in m/s^2, times in s, angles in rad.
    ``profile`` names the vertical CoM acceleration of the stance (eq. 12): ``"paper"`` or
    ``"zero-force"`` (see :mod:`biped.model.profiles`). ``kappa_y``/``kappa_x`` are the gap ratios at the
    apex of the flight (MODEL.md, flight phase). ``dt`` is the largest RK4 step; ``tol`` the largest
    step-doubling error estimate a jump may have (:mod:`biped.engine.jump`), halving dt until it holds.

    The general body (MODEL.md, "The general body"; defaults: the paper's): ``com1``..``com3`` the
    fraction of link i's length from its lower joint (ankle, knee, hip) to its CoM, ``perp1``..``perp3``
    the CoM's offset across the link, m, counter-clockwise of its direction (to the left of the link
    seen from its lower joint); the foot's CoM lies ``com0`` of the way along the sole from the heel to
    the toe and ``perp0`` m above the ankle. ``ankle_height`` (m) is the ankle above the sole; the sole
    reaches ``heel`` m behind the ankle and ``toe`` m ahead of it (each l0 / 2 unless given): it is the
    support polygon, and its centre the stance origin, where eq. (14) puts the ZMP.
    """

    l0: float = 0.2  # m, foot (its inertia m0 l0^2 / 12 and its sole heel = toe = l0 / 2 unless given)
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
    com0: float = 0.5  # 1, foot: its CoM along the sole, from the heel (0) to the toe (1)
    com1: float = 0.5  # 1, shank: its CoM along it, from the ankle (0) to the knee (1)
    com2: float = 0.5  # 1, thigh: from the knee (0) to the hip (1)
    com3: float = 0.5  # 1, torso: from the hip (0) to the head (1)
    perp0: float = 0.0  # m, foot: its CoM above the ankle
    perp1: float = 0.0  # m, shank: its CoM across the link, counter-clockwise of its direction
    perp2: float = 0.0  # m, thigh: the same
    perp3: float = 0.0  # m, torso: the same
    ankle_height: float = 0.0  # m, the ankle above the sole
    heel: float | None = None  # m, the sole behind the ankle, l0 / 2 unless given
    toe: float | None = None  # m, the sole ahead of the ankle, l0 / 2 unless given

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
        for name in ("kappa_y", "kappa_x", "phi1", "phi2", "phi3") + COM_FRACTIONS + COM_OFFSETS:
            object.__setattr__(self, name, _check_finite(name, getattr(self, name)))
        for name in ("ankle_height",) + SOLE:
            value = getattr(self, name)
            value = self.l0 / 2 if value is None and name in SOLE else _check_finite(name, value)
            if value < 0.0:
                raise ValueError(f"{name}: {getattr(self, name)!r} m must not be negative")
            object.__setattr__(self, name, value)
        if not self.heel + self.toe > 0.0:
            raise ValueError(f"toe: the sole from heel = {self.heel!r} m behind the ankle to toe = {self.toe!r} m "
                             "ahead of it has no length")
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

        Inertias that were derived from mass and length, and a sole extent derived from l0, are derived
        again from the new values.
        """
        values = self.as_dict()
        for name, mass, length in zip(INERTIAS, MASSES, LENGTHS):
            derived = getattr(self, mass) * getattr(self, length) ** 2 / 12.0
            if name not in changes and values[name] == derived:
                values[name] = None
        for name in SOLE:  # the sole's extent derived from l0 follows l0
            if name not in changes and values[name] == self.l0 / 2:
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
    def body(self) -> tuple[float, ...]:
        """(com0..com3, perp0..perp3, ankle_height, heel, toe): the general body's values (MODEL.md)."""
        return tuple(getattr(self, name) for name in BODY)

    @property
    def model_constants(self) -> tuple[float, ...]:
        """(l0..l3, m0..m3, I0..I3, g, com0..com3, perp0..perp3, ankle_height, heel, toe): the constants
        every generated function takes (:data:`biped.model.equations.CONSTANTS`)."""
        return self.lengths + self.masses + self.inertias + (self.g,) + self.body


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
