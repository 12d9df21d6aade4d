"""Wind in the world frame: a steady wind, a 1-cos discrete gust and Dryden turbulence (docs/model.md §9).

The turbulence follows the low-altitude Dryden model of MIL-F-8785C (and MIL-HDBK-1797): the
longitudinal and lateral components ``u`` and ``v`` lie along world x and y, the vertical ``w`` along
world z. Each is Gaussian white noise through its shaping filter,

* ``H_u(s) = sigma_u sqrt(2 T_u) / (1 + T_u s)``,
* ``H_v(s) = sigma_v sqrt(T_v) (1 + sqrt(3) T_v s) / (1 + T_v s)^2`` (and ``w`` alike),

with ``T = L / V``: a frozen field of scale length ``L`` crossed at the airspeed ``V`` (Taylor's
hypothesis). The filters are written as state space and discretised exactly for the communication
step ``h``: the state at ``t + h`` is ``F x + L e`` with ``F = exp(A h)``, ``L L^T`` the covariance the
white noise adds over the step (its integral in closed form) and ``e`` standard normal. The state
starts in its stationary distribution, so the turbulence has its standard deviation from the first
sample, at any step.

The noise is counter based: the ``n``-th standard normal of a seed is a function of the seed and ``n``
alone (:func:`normal_pair`: 32-bit integer hashes, then Box-Muller), computed in integer arithmetic that
Python and compiled code do alike. A run's turbulence is then a function of the seed and of the
steps taken, the same in every host, in FMI 2.0 and 3.0 and in the batch engine, and the wind
component's FMU state (its step count and five filter states) replays it after a rollback.

Plain floats, as the other kernels: the wind FMU calls them from Python, the batch engine compiles them.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import cos, exp, expm1, log, pi, sin, sqrt

from .fields import param, validate
from .records import parameter_names, parameter_values, record

__all__ = [
    "AIRSPEED_FLOOR",
    "FT",
    "KERNELS",
    "WindConstants",
    "WindParams",
    "advance",
    "constants",
    "dryden",
    "gust",
    "initial_state",
    "mix32",
    "normal",
    "normal_pair",
    "velocity",
]

FT = 0.3048
"""A foot [m]: MIL-F-8785C writes its formulas with heights and scale lengths in feet."""
ALTITUDE_RANGE_FT = (10.0, 1000.0)
"""The heights of the standard's low-altitude model [ft]; the altitude is clamped into it."""
AIRSPEED_FLOOR = 1.0
"""The least airspeed [m/s] through the frozen field: a hovering vehicle crosses it at this speed.

Taylor's hypothesis has no meaning at zero airspeed (the time constants ``L / V`` grow without bound);
1 m/s keeps the turbulence's time scale that of a slow drift, tens of seconds at mission heights."""
_PAIRS = 3  # pairs of normals drawn per step: five normals, one for u and two each for v and w
_MASK = 0xFFFFFFFF
_TWO_PI = 2.0 * pi
_SQRT3 = sqrt(3.0)


@dataclass(frozen=True, slots=True)
class WindParams:
    """The wind component's parameters: steady wind, gust and turbulence (docs/model.md §9)."""

    mean_x: float = param(0.0, "m/s", "steady wind along world x")
    mean_y: float = param(0.0, "m/s", "steady wind along world y")
    mean_z: float = param(0.0, "m/s", "steady wind along world z (up)")
    gust_start: float = param(0.0, "s", "time the 1-cos gust begins")
    gust_length: float = param(1.0, "s", "duration of the 1-cos gust", gt=0.0)
    gust_x: float = param(0.0, "m/s", "peak of the gust along world x (0: no gust)")
    gust_y: float = param(0.0, "m/s", "peak of the gust along world y")
    gust_z: float = param(0.0, "m/s", "peak of the gust along world z")
    turbulence_W20: float = param(
        0.0, "m/s", "wind speed at 20 ft setting the Dryden intensities (MIL-F-8785C); 0 is no turbulence",
        ge=0.0, le=100.0)
    altitude: float = param(4.0, "m", "altitude of the Dryden model, clamped to 10..1000 ft (3.048..304.8 m)",
                            gt=0.0)
    airspeed: float = param(0.0, "m/s", "speed through the frozen turbulence field; below 1 m/s it is taken as 1 m/s",
                            ge=0.0)
    seed: int = param(1, "", "seed of the turbulence's Gaussian noise", ge=0, le=2**31 - 1)

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True, slots=True)
class Dryden:
    """The low-altitude Dryden model's figures for a set of :class:`WindParams` (SI units)."""

    sigma_u: float  # [m/s]
    sigma_v: float  # [m/s]
    sigma_w: float  # [m/s]
    L_u: float  # [m]
    L_v: float  # [m]
    L_w: float  # [m]
    airspeed: float  # [m/s], floored
    altitude_ft: float  # [ft], clamped

    @property
    def axes(self) -> tuple[tuple[float, float, int], ...]:
        """``(sigma [m/s], T = L / V [s], order of the shaping filter)`` of u, v and w, in this order."""
        V = self.airspeed
        return ((self.sigma_u, self.L_u / V, 1), (self.sigma_v, self.L_v / V, 2), (self.sigma_w, self.L_w / V, 2))


def dryden(p: WindParams) -> Dryden:
    """The intensities and scale lengths of MIL-F-8785C's low-altitude model for ``p``.

    ``L_w = h``, ``L_u = L_v = h / (0.177 + 0.000823 h)^1.2``, ``sigma_w = 0.1 W20`` and ``sigma_u = sigma_v =
    sigma_w / (0.177 + 0.000823 h)^0.4``, with ``h`` the altitude in feet clamped to 10..1000 ft.
    """
    lo, hi = ALTITUDE_RANGE_FT
    h = min(max(p.altitude / FT, lo), hi)
    base = 0.177 + 0.000823 * h
    sigma_w = 0.1 * p.turbulence_W20
    sigma_uv = sigma_w / base**0.4
    L_uv = h / base**1.2 * FT
    return Dryden(sigma_uv, sigma_uv, sigma_w, L_uv, L_uv, h * FT, max(p.airspeed, AIRSPEED_FLOOR), h)


_DERIVED = ("turbulent", "key", "u_a", "u_b", "u_c",
            "v_f11", "v_f12", "v_f21", "v_f22", "v_l11", "v_l21", "v_l22", "v_s1", "v_s2", "v_c1", "v_c2",
            "w_f11", "w_f12", "w_f21", "w_f22", "w_l11", "w_l21", "w_l22", "w_s1", "w_s2", "w_c1", "w_c2")

WindConstants = record("WindConstants", parameter_names(WindParams) + _DERIVED, """What the wind's kernels read.

Every field of :class:`WindParams` as a float, then, for one communication step: ``turbulent`` (1 or 0),
``key`` (the seed's noise key), the first-order filter of ``u`` (``x' = a x + b e``, output ``c x``, the
state of unit variance) and the second-order filters of ``v`` and ``w`` (``F`` by rows, the lower
triangle of ``L``, the stationary standard deviations ``s1, s2`` of the two states, and the output row
``c1, c2``).""", __name__)


def _moments(b: float, h: float) -> tuple[float, float, float]:
    """``I_n = integral over [0, h] of tau^n exp(-2 b tau)`` for n = 0, 1, 2: by series where ``2 b h < 1``
    (the closed forms cancel there), else in closed form."""
    c = 2.0 * b
    z = c * h
    if z < 1.0:
        out = []
        for n in (0, 1, 2):
            total, term, k = 0.0, 1.0, 0  # term = (-z)^k / k!
            while True:
                add = term / (n + k + 1)
                total += add
                if abs(add) < 1e-18 * abs(total):
                    break
                k += 1
                term *= -z / k
            out.append(total * h ** (n + 1))
        return out[0], out[1], out[2]
    e = exp(-z)
    return -expm1(-z) / c, (1.0 - e * (1.0 + z)) / c**2, (2.0 - e * (2.0 + 2.0 * z + z * z)) / c**3


def _second_order(sigma: float, T: float, h: float) -> tuple[float, ...]:
    """``(F11, F12, F21, F22, L11, L21, L22, s1, s2, c1, c2)`` of ``sigma sqrt(T) (1 + sqrt(3) T s)/(1 + T s)^2``
    in companion form ``A = [[0, 1], [-b^2, -2b]]``, ``B = [0, 1]``, ``b = 1/T``, over a step ``h``."""
    b = 1.0 / T
    e, bh = exp(-b * h), b * h
    I0, I1, I2 = _moments(b, h)
    q11, q12, q22 = I2, I1 - b * I2, I0 - 2.0 * b * I1 + b * b * I2
    l11 = sqrt(q11)
    l21 = q12 / l11
    l22 = sqrt(max(q22 - l21 * l21, 0.0))
    gain = sigma * sqrt(T)  # the stationary covariance is diag(1/(4 b^3), 1/(4 b)): the output variance sigma^2
    return (e * (1.0 + bh), e * h, -e * b * bh, e * (1.0 - bh), l11, l21, l22,
            sqrt(0.25 / b**3), sqrt(0.25 / b), gain * b * b, gain * _SQRT3 * b)


def constants(p: WindParams, h: float) -> WindConstants:
    """What the wind's kernels read of ``p`` for the communication step ``h`` [s] (> 0)."""
    (sigma_u, Tu, _), (sigma_v, Tv, _), (sigma_w, Tw, _) = dryden(p).axes
    turbulent = p.turbulence_W20 > 0.0
    v, w = _second_order(sigma_v, Tv, h), _second_order(sigma_w, Tw, h)
    values = dict(turbulent=1.0 if turbulent else 0.0, key=float(mix32(p.seed ^ 0x5BD1E995)),
                  u_a=exp(-h / Tu), u_b=sqrt(-expm1(-2.0 * h / Tu)), u_c=sigma_u)
    names = ("f11", "f12", "f21", "f22", "l11", "l21", "l22", "s1", "s2", "c1", "c2")
    values.update({f"v_{n}": x for n, x in zip(names, v, strict=True)})
    values.update({f"w_{n}": x for n, x in zip(names, w, strict=True)})
    return WindConstants(**parameter_values(p), **values)


# ------------------------------------------------------------------------------------------------ kernels
def mix32(x: int) -> int:
    """A bijective 32-bit integer hash (C. Wellons' "lowbias32"): the low 32 bits of ``x``, mixed.

    Every intermediate value is below 2^64 and every shift is of a value below 2^32, so 64-bit
    wrapping arithmetic (compiled code) and Python's integers give the same bits."""
    x &= _MASK
    x ^= x >> 16
    x = (x * 0x7FEB352D) & _MASK
    x ^= x >> 15
    x = (x * 0x846CA68B) & _MASK
    x ^= x >> 16
    return x


def normal_pair(key: int, m: int) -> tuple[float, float]:
    """The ``m``-th pair of standard normals of the noise ``key`` (normals ``2m`` and ``2m + 1``): Box-Muller on
    two 53-bit uniforms made of four hashes of the counter."""
    j = 4 * m
    a, b = mix32(mix32(j) ^ key), mix32(mix32(j + 1) ^ key)
    c, d = mix32(mix32(j + 2) ^ key), mix32(mix32(j + 3) ^ key)
    u1 = ((a >> 5) * 67108864 + (b >> 6)) * (1.0 / 9007199254740992.0)  # [0, 1), as CPython's random()
    u2 = ((c >> 5) * 67108864 + (d >> 6)) * (1.0 / 9007199254740992.0)
    r, angle = sqrt(-2.0 * log(1.0 - u1)), _TWO_PI * u2
    return r * cos(angle), r * sin(angle)


def normal(key: int, n: int) -> float:
    """The ``n``-th standard normal of the noise ``key`` (of :func:`normal_pair`)."""
    return normal_pair(key, n // 2)[n % 2]


def gust(c: WindConstants, t: float) -> tuple[float, float, float]:
    """The 1-cos gust at ``t`` [s]: ``g (1 - cos(2 pi (t - start)/length))/2`` inside the gust, else zero."""
    tau = (t - c.gust_start) / c.gust_length
    if not 0.0 < tau < 1.0:
        return 0.0, 0.0, 0.0
    s = 0.5 * (1.0 - cos(_TWO_PI * tau))
    return s * c.gust_x, s * c.gust_y, s * c.gust_z


def initial_state(c: WindConstants) -> tuple[float, float, float, float, float]:
    """The filters' state at the start, drawn from its stationary distribution (pairs 0 to 2)."""
    if not c.turbulent:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    key = int(c.key)
    e0, e1 = normal_pair(key, 0)
    e2, e3 = normal_pair(key, 1)
    e4, _ = normal_pair(key, 2)
    return e0, c.v_s1 * e1, c.v_s2 * e2, c.w_s1 * e3, c.w_s2 * e4


def advance(c: WindConstants, s: tuple[float, float, float, float, float],
            k: int) -> tuple[float, float, float, float, float]:
    """The filters' state after the ``k``-th step (k >= 1) from the state ``s`` before it (pairs 3k to 3k + 2)."""
    if not c.turbulent:
        return s
    key, m = int(c.key), _PAIRS * k
    xu, v1, v2, w1, w2 = s
    e0, e1 = normal_pair(key, m)
    e2, e3 = normal_pair(key, m + 1)
    e4, _ = normal_pair(key, m + 2)
    return (c.u_a * xu + c.u_b * e0,
            c.v_f11 * v1 + c.v_f12 * v2 + c.v_l11 * e1, c.v_f21 * v1 + c.v_f22 * v2 + (c.v_l21 * e1 + c.v_l22 * e2),
            c.w_f11 * w1 + c.w_f12 * w2 + c.w_l11 * e3, c.w_f21 * w1 + c.w_f22 * w2 + (c.w_l21 * e3 + c.w_l22 * e4))


def velocity(c: WindConstants, t: float, s: tuple[float, float, float, float, float]) -> tuple[float, float, float]:
    """The wind at ``t`` [s] in the world frame [m/s]: the steady wind, the gust and the filters' outputs."""
    gx, gy, gz = gust(c, t)
    xu, v1, v2, w1, w2 = s
    return (c.mean_x + gx + c.u_c * xu, c.mean_y + gy + (c.v_c1 * v1 + c.v_c2 * v2),
            c.mean_z + gz + (c.w_c1 * w1 + c.w_c2 * w2))


KERNELS = (mix32, normal_pair, normal, gust, initial_state, advance, velocity)
"""The wind's kernels, callees before callers (what a compiler of the core takes)."""
