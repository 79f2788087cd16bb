"""Physical model of the pursuit arena (Yasuda et al.; docs/pursuit-model.md).

Everything the source leaves open is a field of `Arena` with the default documented here and in
docs/symmetry-study.md. `Arena.pack()` gives the float64 parameter vector the kernels read; the
index constants below name its slots.

Robot: a disc (diameter 0.12 m, mass 0.4 kg) on two wheels at distance r from its centre. Eq. 2 in
body coordinates: wheel torques T_L, T_R drive the longitudinal speed v and the turn rate w,
    M dv/dt = (T_L + T_R) / R_t - c_v v            (longitudinal floor friction)
    I dw/dt = (T_R - T_L) r / R_t - c_w w          (rotational floor friction)
    dx/dt = v cos(theta), dy/dt = v sin(theta), dtheta/dt = w
and lateral no-slip is exact (the wheels' lateral friction cancels any sideways velocity).
c_w = c_v r^2 is the friction of the two wheels about the centre. An action is a pair of torques
in units of T0 = c_v v_max R_t / 2, so MOVE_F's terminal speed is exactly the case's maximum speed
and a turn in place spins at v_max / r.
Sensors (`sensor_axis`): a sensor sits at angle alpha on the 0.04 m circle; with "radial" (the
default, the chapter's section 5.1) its visual axis points at alpha + gamma from the heading
(gamma measured from the radial direction at the mounting point); with "heading" at gamma.
The right sensor is the mirror image (-alpha, -alpha - gamma or -gamma).
Target (`target`): "two-wheeled" (the default) is a body of the robot's size and mass under the
same Eq. 2 and friction, driven by random motor actions: every `target_hold` sensor samples it
draws a new action (MOVE_F 1/2, TURN_L 1/5, TURN_R 1/5, MOVE_B 1/20, STOP 1/20, from the
counter-based generator, shared by every individual of a generation), with torques in units of
c_v v_target R_t / 2, so its top speed is the case's target speed. "heading-walk" (the first
model built; docs/pursuit-model.md) drives at the case's target speed while its heading takes a
normal step (sd `target_turn_sd`) at every sensor sample and is mirrored at a wall.
Motor readings (docs/pursuit-model.md; the chapter's Fig. 4, "robotic behaviors for each motor
node", is not in our copy of the text, so these are readings, each a field): `turn` "spin" (the
default: the wheels turn in opposite directions and the robot turns in place at v_max / r) or
"pivot" (the inner wheel stands still and the robot pivots about it: centre speed v_max / 2, turn
rate v_max / (2 r)); `backward_speed` is MOVE_B's speed as a fraction of MOVE_F's (1.0, the
default); `stop` "coast" (the default: STOP is zero torque, the floor friction stops the robot
within a few tau) or "brake" (STOP stops the robot at once: its speed and turn rate are set to 0 at
the start of the sample). The readings are the robot's motor nodes: the random target keeps the
default actions (spin, full backward speed, coast). The robot's torques reach the kernels through
the packed parameter vector (`P_TORQUE`), not as a constant frozen at compile time.
The readings never tried before (docs/pursuit-model.md, "Sensor and target readings"): `turn`
"arc" (the inner wheel at `arc_inner` of the outer's torque, the robot drives on while it
turns); `target_drive` (the two-wheeled target's centre speed while it turns, as a fraction of
its top speed: 0, the default, spins in place; 1 keeps driving at full speed, turning at the same
rate); `sensor_sd_deg` and `sensor_clip_deg` (the recognition error); `sensor_detect` "centre"
(the default: ON when the target's centre lies in the wedge) or "disc" (ON when the target's disc
overlaps the wedge); `sensor_range` (None, the default: unbounded; else a sensor sees nothing
whose nearest detected point, the centre or the disc's nearest point, lies beyond it, m). The
target's torques reach the kernels packed too (`P_TARGET_TORQUE`), the sensor readings as
`P_DISC_R` (the detected disc's radius, 0 for the centre) and `P_RANGE2` (the squared limit on
the sensor-to-centre distance, inf when unbounded).
Integrators (`integrator`): "exact" (the default) advances v, w and theta in closed form between
samples (the torques are constant there) and the positions by 2-point Gauss-Legendre quadrature,
one interval per sample, or sub-intervals of `dt` for a sample at whose end the bodies overlap;
"rk4" is the classic RK4 step of `dt` of the first kernel built (kept as the reference for
the step study and the benchmark).
Impacts: plastic, by projection: after every step, overlapping bodies are pushed apart along the
contact normal (robot-target: half each, as for two equal masses; a wall takes the whole
correction), so the normal part of the relative motion is stopped and the tangential part kept.
Speeds are left alone (the wheels slip while a body presses on another), which makes the contact
motion independent of the step: a robot pushing the still target advances at half its speed.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.errors import UserError

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import ArrayLike

ACTIONS = ("MOVE_F", "TURN_L", "TURN_R", "MOVE_B", "STOP")
MOVE_F, TURN_L, TURN_R, MOVE_B, STOP = range(5)
# Wheel torques (left, right) of each action in units of T0.
# These are the default readings (turn "spin", backward speed 1, coast); the random target always
# uses them, the robot those of its arena (`Arena.torques`).
TORQUES = np.array([[1.0, 1.0], [-1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [0.0, 0.0]])
TURNS = ("spin", "pivot", "arc")
STOPS = ("coast", "brake")
DETECTS = ("centre", "disc")

CASES = {"A": (0.2, 0.1), "B": (0.1, 0.2)}  # (robot, target) max speed, m/s
SENSOR_AXES = ("radial", "heading")
TARGETS = ("two-wheeled", "heading-walk")
INTEGRATORS = ("exact", "rk4")
# The two-wheeled target's random actions: cumulative probabilities of MOVE_F, TURN_L, TURN_R,
# MOVE_B, STOP (1/2, 1/5, 1/5, 1/20, 1/20).
TARGET_ACTION_CDF = np.array([0.5, 0.7, 0.9, 0.95, 1.0])
DT_MIN = 1e-4  # s: smaller integration steps are refused (1000 sub-steps per sensor sample)
T_MAX_LIMIT = 3600.0  # s: the longest trial accepted

# Slots of the packed parameter vector.
(P_DT, P_MASS, P_INERTIA, P_RADIUS, P_WHEEL, P_CV, P_CW, P_VROBOT, P_VTARGET, P_D, P_H,
 P_SENSOR_R, P_SAMPLE, P_NOISE_SD, P_NOISE_CLIP, P_TURN_SD, P_WEIGHT_IN, P_NSUB,
 P_FLUSH, P_AXIS_RADIAL, P_TARGET_WHEELED, P_TARGET_HOLD) = range(22)
P_TORQUE = 22  # 10 slots: the robot's (left, right) torques of each action, in units of T0
P_STOP_BRAKE = 32  # 1: STOP sets the robot's speeds to 0 at the start of the sample
P_DISC_R = 33  # the detected disc's radius (m): 0 detects the target's centre
P_RANGE2 = 34  # (sensor range + P_DISC_R)^2, m^2: a target centre farther from a sensor is OFF
P_TARGET_TORQUE = 35  # 10 slots: the random target's (left, right) torques of each action
N_PARAMS = 45
# The slots `Arena.pack` fills with an attribute as it is (the others it derives).
_PLAIN_SLOTS = ((P_DT, "dt"), (P_MASS, "mass"), (P_INERTIA, "inertia"), (P_RADIUS, "radius"),
                (P_WHEEL, "wheel_radius"), (P_CV, "c_v"), (P_VROBOT, "v_robot"),
                (P_VTARGET, "v_target"), (P_D, "distance"), (P_H, "side"),
                (P_SENSOR_R, "sensor_radius"), (P_SAMPLE, "sample"), (P_TURN_SD, "target_turn_sd"),
                (P_WEIGHT_IN, "weight_inside"), (P_FLUSH, "flush"))

# Morphology gene: (alpha_L, beta_L, gamma_L, alpha_R, beta_R, gamma_R) in degrees.
MORPH_LOW = np.array([0.0, 0.0, -90.0, 0.0, 0.0, -90.0])
MORPH_HIGH = np.array([90.0, 50.0, 90.0, 90.0, 50.0, 90.0])
MORPH_NAMES = ("alpha_L", "beta_L", "gamma_L", "alpha_R", "beta_R", "gamma_R")


@dataclass(frozen=True)
class Arena:
    """The pursuit arena's model: bodies, friction, speeds, sensors, target, timing and the open
    readings, with its choices documented in docs/pursuit-model.md."""
    case: str = "A"
    dt: float = 0.05  # s: exact: sub-interval while the bodies touch; rk4: the step (docs)
    mass: float = 0.4  # kg, robot and target
    diameter: float = 0.12  # m, robot and target
    wheel_radius: float = 0.02  # m, R_t (not given in the source)
    tau: float = 0.1  # s, M / c_v: how fast a wheel command reaches its speed (not given)
    distance: float = 0.5  # D, m
    side: float = 4.0  # H, m
    sensor_radius: float = 0.04  # m, circle the sensors sit on
    sample: float = 0.1  # s, sensor sampling (and control) period
    sensor_sd_deg: float = 1.0  # recognition error sd, deg (normal, clipped)
    sensor_clip_deg: float = 3.0  # recognition error clipped to +-3 deg (source)
    target_turn_sd: float = 0.3  # rad, target heading step per sample (not given)
    init_half: float = 0.5  # m, half side of the centre region for the start positions
    t_min: float = 20.0  # s, evaluation time drawn uniformly in [t_min, t_max] per trial
    t_max: float = 90.0
    flush: float = 1e-30  # speeds below this are set to 0 (no subnormal floats)
    robot_speed: float | None = None  # m/s; None: the case's value
    target_speed: float | None = None
    sensor_axis: str = "radial"  # "radial": axis at alpha + gamma; "heading": at gamma
    target: str = "two-wheeled"  # or "heading-walk" (the first model built)
    target_hold: int = 5  # sensor samples each random target action is held (0.5 s)
    integrator: str = "exact"  # or "rk4"
    turn: str = "spin"  # the robot's TURN_L/TURN_R: "spin" in place or "pivot" about a wheel
    backward_speed: float = 1.0  # MOVE_B's speed as a fraction of MOVE_F's
    stop: str = "coast"  # the robot's STOP: "coast" (zero torque) or "brake" (stops at once)
    arc_inner: float = 0.5  # turn "arc": the inner wheel's torque as a fraction of the outer's
    target_drive: float = 0.0  # the two-wheeled target's centre speed while it turns / its top
    sensor_detect: str = "centre"  # ON for the target's centre in the wedge; "disc": its disc
    sensor_range: float | None = None  # m; None: a sensor sees the target at any distance

    def __post_init__(self):
        if self.case not in CASES:
            raise UserError(f"unknown case {self.case!r} (choose A or B)")
        for key, value, names in (("sensor_axis", self.sensor_axis, SENSOR_AXES),
                                  ("target", self.target, TARGETS),
                                  ("integrator", self.integrator, INTEGRATORS),
                                  ("turn", self.turn, TURNS), ("stop", self.stop, STOPS),
                                  ("sensor_detect", self.sensor_detect, DETECTS)):
            if value not in names:
                raise UserError(f"{key}: unknown value {value!r} (choose {' or '.join(names)})")
        check_dt(self.dt, self.sample)
        if not (math.isfinite(self.t_min) and math.isfinite(self.t_max)
                and 0 < self.t_min <= self.t_max <= T_MAX_LIMIT):
            raise UserError(f"t_min, t_max: need 0 < t_min <= t_max <= {T_MAX_LIMIT:g} s, found "
                            f"{self.t_min:g}, {self.t_max:g}")
        b = self.backward_speed
        if isinstance(b, bool) or not isinstance(b, int | float) or not (
                math.isfinite(b) and 0.0 <= b <= 1.0):
            raise UserError(f"backward_speed: must be a fraction of the forward speed in [0, 1], "
                            f"found {b!r}")
        _check_readings(self)
        if not (isinstance(self.target_hold, int) and 1 <= self.target_hold <= 100000):
            raise UserError(f"target_hold: must be a whole number of samples >= 1, found "
                            f"{self.target_hold!r}")

    @property
    def v_robot(self) -> float:
        return CASES[self.case][0] if self.robot_speed is None else self.robot_speed

    @property
    def v_target(self) -> float:
        return CASES[self.case][1] if self.target_speed is None else self.target_speed

    @property
    def radius(self) -> float:
        return self.diameter / 2

    @property
    def inertia(self) -> float:
        return 0.5 * self.mass * self.radius**2  # uniform disc

    @property
    def c_v(self) -> float:
        return self.mass / self.tau

    @property
    def weight_inside(self) -> float:
        return math.sqrt(2.0) * self.side / self.distance  # Eq. 1's alpha inside the circle

    def torques(self) -> np.ndarray:
        """The robot's (left, right) wheel torques of each action in units of T0 (the motor
        readings `turn` and `backward_speed`)."""
        t = TORQUES.copy()
        if self.turn == "pivot":
            t[1] = (0.0, 1.0)  # TURN_L: the left (inner) wheel stands, the right one drives
            t[2] = (1.0, 0.0)
        elif self.turn == "arc":  # the inner wheel at arc_inner of the outer one
            f = float(self.arc_inner)
            t[1] = (f, 1.0)
            t[2] = (1.0, f)
        t[3] = (-float(self.backward_speed), -float(self.backward_speed))
        return t

    def target_torques(self) -> np.ndarray:
        """The random two-wheeled target's (left, right) torques of each action in units of
        c_v v_target R_t / 2: TORQUES, with its turns at centre speed `target_drive` (TURN_L
        (d - 1, d + 1): the turn rate of a spin in place, v_target / r, whatever d is)."""
        t = TORQUES.copy()
        d = float(self.target_drive)
        if d != 0.0:
            t[1] = (d - 1.0, d + 1.0)
            t[2] = (d + 1.0, d - 1.0)
        return t

    def motor_reading(self) -> dict:
        return {"turn": self.turn, "backward_speed": float(self.backward_speed),
                "stop": self.stop}

    def readings(self) -> dict:
        """The readings added after the motor readings, each only where it differs from its
        default (so the JSON of a default model is what it was before them)."""
        out = {}
        for name, default in READING_DEFAULTS.items():
            value = getattr(self, name)
            if value != default:
                out[name] = float(value) if isinstance(value, int | float) else value
        return out

    def with_(self, **kw: Any) -> Arena:
        return replace(self, **kw)

    def to_json(self) -> dict:
        return asdict(self)

    def pack(self) -> np.ndarray:
        p = np.zeros(N_PARAMS)
        for slot, name in _PLAIN_SLOTS:
            p[slot] = getattr(self, name)
        p[P_CW] = self.c_v * self.radius**2
        p[P_NOISE_SD] = math.radians(self.sensor_sd_deg)
        p[P_NOISE_CLIP] = math.radians(self.sensor_clip_deg)
        p[P_NSUB] = round(self.sample / self.dt)
        p[P_AXIS_RADIAL] = 1.0 if self.sensor_axis == "radial" else 0.0
        p[P_TARGET_WHEELED] = 1.0 if self.target == "two-wheeled" else 0.0
        p[P_TARGET_HOLD] = self.target_hold
        p[P_TORQUE:P_TORQUE + 10] = self.torques().reshape(-1)
        p[P_STOP_BRAKE] = 1.0 if self.stop == "brake" else 0.0
        disc = self.radius if self.sensor_detect == "disc" else 0.0
        p[P_DISC_R] = disc
        p[P_RANGE2] = math.inf if self.sensor_range is None else (self.sensor_range + disc) ** 2
        p[P_TARGET_TORQUE:P_TARGET_TORQUE + 10] = self.target_torques().reshape(-1)
        return p


# The readings `Arena.readings` reports off their defaults (docs/pursuit-model.md).
READING_DEFAULTS = {"arc_inner": 0.5, "target_drive": 0.0, "sensor_sd_deg": 1.0,
                    "sensor_clip_deg": 3.0, "sensor_detect": "centre", "sensor_range": None}


def _fraction(key: str, value, low: float, high: float, high_open: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not (
            math.isfinite(value) and low <= value and (value < high if high_open
                                                        else value <= high)):
        raise UserError(f"{key}: must be a number in [{low:g}, {high:g}{')' if high_open else ']'}"
                        f", found {value!r}")
    return float(value)


def check_combination(turn: str, arc_inner: float, target: str, target_drive: float,
                      key: Callable[[str], str] = lambda name: name) -> None:
    """A reading set where it does not apply is refused (`key` names a key as the user wrote
    it: `task.arc_inner`, `--arc-inner`)."""
    if turn != "arc" and arc_inner != READING_DEFAULTS["arc_inner"]:
        raise UserError(f"{key('arc_inner')}: applies only when {key('turn')} is arc (it is "
                        f"{turn!r})")
    if target != "two-wheeled" and target_drive != 0.0:
        raise UserError(f"{key('target_drive')}: applies to the two-wheeled target only "
                        f"({key('target')} is {target!r})")


def _check_readings(a: Arena) -> None:
    """The readings never tried before: ranges, and a reading that does not apply refused."""
    _fraction("arc_inner", a.arc_inner, 0.0, 1.0, high_open=True)
    _fraction("target_drive", a.target_drive, 0.0, 1.0)
    check_combination(a.turn, a.arc_inner, a.target, a.target_drive)
    _fraction("sensor_sd_deg", a.sensor_sd_deg, 0.0, 90.0)
    _fraction("sensor_clip_deg", a.sensor_clip_deg, 0.0, 90.0)
    if a.sensor_range is not None:
        r = a.sensor_range
        if isinstance(r, bool) or not isinstance(r, int | float) or not (
                math.isfinite(r) and r > 0):
            raise UserError(f"sensor_range: must be a distance > 0 m (or none), found {r!r}")


def check_dt(dt: float | str, sample: float = 0.1, key: str = "dt") -> float:
    """A finite integration step in [DT_MIN, sample] that divides the sensor period."""
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise UserError(f"{key}: expected a number of seconds, found {dt!r}") from None
    if not math.isfinite(dt) or not DT_MIN <= dt <= sample:
        raise UserError(f"{key}={dt:g} must be between {DT_MIN:g} and {sample:g} s and divide "
                        f"the sensor period {sample:g} s")
    n = sample / dt
    if abs(n - round(n)) > 1e-9 * n:
        raise UserError(f"{key}={dt:g} must divide the sensor period {sample:g} s")
    return dt


def check_morph(morph: ArrayLike) -> np.ndarray:
    """Degrees in, validated float64[6] out (UserError names the bad gene)."""
    m = np.asarray(morph, dtype=float).reshape(-1)
    if m.size != 6:
        raise UserError(f"morphology needs 6 angles aL,bL,gL,aR,bR,gR, got {m.size}")
    for i, name in enumerate(MORPH_NAMES):
        if not (MORPH_LOW[i] <= m[i] <= MORPH_HIGH[i]) or not math.isfinite(m[i]):
            raise UserError(
                f"{name}={m[i]:g} deg is outside [{MORPH_LOW[i]:g}, {MORPH_HIGH[i]:g}]"
            )
    return m
