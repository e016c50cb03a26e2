"""Ocean waves and boat motion (paper Section VII-B).

An ocean surface is a sum of deep-water modes on a periodic square domain: amplitudes
from a directional spectrum (Phillips, the paper's choice; or JONSWAP / Pierson-Moskowitz
with significant wave height and peak period), random phases from a seed, each mode
evolving with omega = sqrt(g |k|). :func:`surface_grid` synthesises the surface on the
domain's grid by inverse FFT; :func:`surface_at` evaluates the same modes at any points
(the hull's), exactly. The boat's roll and pitch come from the plane through three
points of the surface under its hull (bow and the two stern corners), through the
model's own pose equations (Eqs. 4, 7, 8), its heave from their mean height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .validation import finite

G = 9.81  # m/s^2

#: Douglas / WMO sea-state code (WMO code table 3700): significant wave height range, m.
SEA_STATES = {0: (0.0, 0.0), 1: (0.0, 0.1), 2: (0.1, 0.5), 3: (0.5, 1.25), 4: (1.25, 2.5), 5: (2.5, 4.0),
              6: (4.0, 6.0), 7: (6.0, 9.0), 8: (9.0, 14.0), 9: (14.0, 20.0)}


#: Modes per side at most: the hull's surface is summed over n^2 modes, 128 times at once.
MAX_MODES = 512


class WaveError(ValueError):
    """Invalid sea, spectrum or hull parameters."""


def _finite(name: str, value, lo: float | None = None, lo_open: bool = False, optional: bool = False):
    """``value`` as a float if a finite number (:func:`psr.validation.finite`, above
    ``lo``); None passes where ``optional``; else a :class:`WaveError` naming it."""
    if value is None and optional:
        return None
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) \
        and finite(value)
    if ok and lo is not None:
        ok = value > lo if lo_open else value >= lo
    if not ok:
        bound = "" if lo is None else f" {'>' if lo_open else '>='} {lo:g}"
        raise WaveError(f"{name} must be a finite number{bound}, got {value!r}")
    return float(value)


def sea_state(code: int) -> dict:
    """Spectrum parameters for a Douglas / WMO sea-state code.

    Significant wave height: the upper end of the code's range (the rig is sized for it:
    2.5 m at state 4). Peak period and wind speed: a fully developed Pierson-Moskowitz
    sea of that height, Hs = 0.21 U^2 / g and Tp = 2 pi U / (0.877 g) at wind speed U
    (19.5 m above the sea). State 4 gives Hs 2.5 m, U 10.8 m/s, Tp 7.9 s, inside the
    5-15 s open-ocean periods the paper cites.
    """
    if isinstance(code, bool) or code not in SEA_STATES:
        raise WaveError(f"unknown sea-state code {code!r}: the Douglas / WMO code runs 0..9")
    hs = SEA_STATES[code][1]
    wind = math.sqrt(hs * G / 0.21)
    tp = 2 * math.pi * wind / (0.877 * G) if hs > 0 else math.inf
    return {"significant_height_m": hs, "peak_period_s": tp, "wind_speed_mps": wind}


@dataclass(frozen=True)
class Sea:
    """Spectral modes of one sea: wavenumbers (m,), (m,) and complex amplitudes (m,)."""

    kx: np.ndarray
    ky: np.ndarray
    amplitude: np.ndarray
    domain_m: float
    n: int

    @property
    def omega(self) -> np.ndarray:
        return np.sqrt(G * np.hypot(self.kx, self.ky))

    @property
    def significant_height_m(self) -> float:
        """4 sqrt(m0), m: m0 = sum |a|^2 / 2 is the surface's variance over the domain
        (Parseval) and, over a long record, at a point (on average over the phases: modes
        of one frequency interfere there)."""
        return 4 * math.sqrt(0.5 * float(np.sum(np.abs(self.amplitude) ** 2)))


def _grid(domain_m: float, n: int):
    if not (math.isfinite(domain_m) and domain_m > 0):
        raise WaveError(f"domain size must be a positive length in metres, got {domain_m!r}")
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 4 or n % 2 or n > MAX_MODES:
        raise WaveError(f"resolution must be an even integer in [4, {MAX_MODES}] (modes per side), got {n!r}")
    k = 2 * np.pi * np.fft.fftfreq(n, d=domain_m / n)
    kx, ky = np.meshgrid(k, k, indexing="xy")
    return kx, ky, (2 * np.pi / domain_m) ** 2


def _spreading(theta, direction_rad, spread):
    """cos^(2s) directional spreading over the half-plane of travel, normalised to unit
    integral over theta; ``spread=None``: long-crested."""
    d = np.cos(theta - direction_rad)
    if spread is None:
        return None
    s = float(spread)
    norm = math.gamma(s + 1) / (math.sqrt(math.pi) * math.gamma(s + 0.5))
    return norm * np.abs(d) ** (2 * s) * (d > 0)


def _omega_spectrum(spectrum, w, significant_height_m, peak_period_s, gamma):
    """S(omega), m^2 s/rad, of the Pierson-Moskowitz (Bretschneider) or JONSWAP spectrum
    with Goda's normalisation (1 - 0.287 ln gamma: 4 sqrt(m0) is Hs within 0.2 % at gamma 3.3)."""
    wp = 2 * np.pi / peak_period_s
    pm = (5.0 / 16.0) * significant_height_m**2 * wp**4 / w**5 * np.exp(-1.25 * (wp / w) ** 4)
    if spectrum == "jonswap":
        sigma = np.where(w <= wp, 0.07, 0.09)
        pm = pm * gamma ** np.exp(-((w - wp) ** 2) / (2 * sigma**2 * wp**2)) * (1 - 0.287 * math.log(gamma))
    return pm


def frequency_spectrum(spectrum: str, f_hz, significant_height_m: float, peak_period_s: float,
                       gamma: float = 3.3) -> np.ndarray:
    """The variance density S(f), m^2/Hz, at frequencies ``f_hz`` (Hz, any shape) of the
    "jonswap" or "pierson-moskowitz" spectrum that :func:`sea` spreads over its modes."""
    if spectrum not in ("jonswap", "pierson-moskowitz"):
        raise WaveError(f"no frequency spectrum for {spectrum!r}: jonswap or pierson-moskowitz")
    significant_height_m = _finite("significant wave height (m)", significant_height_m, 0.0)
    peak_period_s = _finite("peak period (s)", peak_period_s, 0.0, lo_open=True)
    gamma = _finite("JONSWAP peak enhancement gamma", gamma, 1.0)
    w = 2 * np.pi * np.asarray(f_hz, float)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = 2 * np.pi * _omega_spectrum(spectrum, w, significant_height_m, peak_period_s, gamma)
    return np.where(w > 0, np.nan_to_num(s), 0.0)


#: A sea's significant height, 4 sqrt(m0) of its modes, must be within this fraction of the
#: one asked for: a grid that cannot hold the spectrum (a domain shorter than its long
#: waves, a grid coarser than its short ones or than its peak) is refused, naming one that can.
HS_TOLERANCE = 0.05
#: The largest domain a sea may have, m (the config schema's).
MAX_DOMAIN_M = 100000.0


def _ceil2(x: float) -> float:
    """``x`` rounded up to two significant digits (a domain anyone can type)."""
    step = 10.0 ** (math.floor(math.log10(x)) - 1)
    return float(f"{math.ceil(x / step - 1e-9) * step:.2g}")


def _metres(x: float) -> str:
    return f"{x:.3g}" if x < 1000 else f"{x:,.0f}"


def _height_of(variance) -> float:
    return 4 * math.sqrt(float(np.sum(variance)))


def _phillips_small(wind_speed_mps: float) -> tuple[float, float]:
    """The Phillips spectrum's wind length L = U^2 / g and its short-wave damping length (m)."""
    L = wind_speed_mps**2 / G
    return L, L / 1000.0


#: Waves break steeper than this height over wavelength (Michell's limit, H/L = 1/7).
BREAKING_STEEPNESS = 1 / 7


def peak_wavelength_m(spectrum: str, peak_period_s: float | None = None,
                      wind_speed_mps: float | None = None) -> float:
    """The sea's peak wavelength in deep water, metres: g Tp^2 / 2 pi for JONSWAP and
    Pierson-Moskowitz, 2 pi U^2 / g for Phillips (where its variance per ln k peaks,
    as :func:`sea_grid` takes it)."""
    if spectrum == "phillips":
        return 2 * np.pi * _phillips_small(wind_speed_mps)[0]
    return G * peak_period_s**2 / (2 * np.pi)


def phillips_variance(wind_speed_mps: float) -> float:
    """The whole (unscaled) variance of :func:`mode_variance`'s Phillips spectrum, m^2: its
    integral over the wavenumber plane, (pi / 2) int exp(-1/(kL)^2 - (k l)^2) k^-3 dk
    = (pi / 2) l L K_1(2 l / L), in closed form (s = k^-2 makes it a Bessel integral)."""
    from scipy.special import k1

    L, small = _phillips_small(wind_speed_mps)
    return 0.5 * math.pi * small * L * float(k1(2 * small / L))


def _held_height(spectrum, variance, significant_height_m, wind_speed_mps) -> float:
    """The significant height the grid's modes hold, m: 4 sqrt(their variance); for the
    Phillips spectrum (whose scale is the height asked for) the height asked for times the
    square root of the fraction of its whole variance on the grid."""
    if spectrum == "phillips":
        return significant_height_m * math.sqrt(float(np.sum(variance)) / phillips_variance(wind_speed_mps))
    return _height_of(variance)


def sea_grid(spectrum: str, peak_period_s: float | None, *, n: int = 128,
             spread: float | None = 2.0, direction_deg: float = 0.0, gamma: float = 3.3,
             min_domain_m: float = 1.0, max_n: int = MAX_MODES,
             wind_speed_mps: float | None = None) -> tuple[float, int] | None:
    """A domain (m) and modes per side whose JONSWAP or Pierson-Moskowitz sea of peak period
    ``peak_period_s`` (or Phillips sea of wind ``wind_speed_mps``: ``peak_period_s`` is then
    not used) has the asked significant height (any: the spectrum scales as Hs^2)
    within half of :data:`HS_TOLERANCE`: ``n`` or more modes (up to ``max_n``, at most
    :data:`MAX_MODES`), the smallest domain of 4 to 48 peak wavelengths at least
    ``min_domain_m`` (the hull's). None where there is none.

    Deep-water waves scale with the peak wavelength g Tp^2 / (2 pi) (Phillips: 2 pi U^2 / g,
    where its variance per ln k peaks), so a grid spanning the same number of peak
    wavelengths holds the same fraction of any Tp's (or wind's) spectrum."""
    if spectrum == "phillips":
        wavelength = 2 * np.pi * _phillips_small(wind_speed_mps)[0]
    else:
        wavelength = G * peak_period_s**2 / (2 * np.pi)
    for modes in sorted({m for m in (n, 128, 256, MAX_MODES) if n <= m <= min(max_n, MAX_MODES)}):
        tried = set()
        for waves_per_domain in (4, 6, 8, 12, 16, 24, 32, 48):
            domain = _ceil2(max(waves_per_domain * wavelength, min_domain_m, 1.0))
            if domain > MAX_DOMAIN_M or domain / wavelength > 50:  # (or more waves than 48, held to the hull)
                break
            if domain in tried:
                continue
            tried.add(domain)
            _, _, variance = mode_variance(spectrum, domain, modes, direction_deg, 1.0, peak_period_s,
                                            wind_speed_mps, spread, gamma)
            if abs(_held_height(spectrum, variance, 1.0, wind_speed_mps) - 1.0) <= HS_TOLERANCE / 2:
                return domain, modes
    return None


#: The grid a sea is simulated on unless the user sets one, or the spectrum needs another
#: (:func:`choose_grid`): a square of 400 m with 128 modes per side.
DEFAULT_DOMAIN_M = 400.0
DEFAULT_N = 128
#: The most modes per side :func:`choose_grid` takes unasked: a profile's cost grows as n^2
#: (the hull's surface is summed over n^2 / 2 modes): at most 4 times the default's modes.
#: More, and the sea is refused naming the grid; a user who gives it pays for it.
CHOSEN_MAX_N = 256


def choose_grid(spectrum: str, *, significant_height_m: float | None, peak_period_s: float | None,
                wind_speed_mps: float | None = None, domain_m: float | None = None, n: int | None = None,
                direction_deg: float = 0.0, spread: float | None = 2.0, gamma: float = 3.3,
                min_domain_m: float = 1.0) -> tuple[float, int]:
    """The grid (domain, m; modes per side) to simulate this sea on: ``domain_m`` and ``n``
    where given (None: not given, to be chosen).

    Given both, they are the grid. Otherwise the default, :data:`DEFAULT_DOMAIN_M` x
    :data:`DEFAULT_N` (for what is not given), where it holds the sea (:func:`grid_problem`)
    and the hull (``min_domain_m``): every sea it held keeps its grid, and its profile its
    bytes. Else, for JONSWAP and Pierson-Moskowitz, the grid :func:`sea_grid` picks (a domain
    of 4 to 48 peak wavelengths) with ``n`` kept if given; a ``domain_m`` given keeps its
    length and takes the fewest modes per side, of 128 and 256, that hold the sea: never
    more than :data:`CHOSEN_MAX_N` unasked. Where nothing holds it, the default: :func:`sea` and :func:`grid_problem` then refuse
    it, naming a grid that would, as for a grid the user gave."""
    domain = DEFAULT_DOMAIN_M if domain_m is None else domain_m
    modes = DEFAULT_N if n is None else n
    if domain_m is not None and n is not None:
        return domain, modes

    def holds(d, m):
        try:
            return d >= min_domain_m and grid_problem(
                spectrum, significant_height_m=significant_height_m, peak_period_s=peak_period_s,
                wind_speed_mps=wind_speed_mps, domain_m=d, n=m, direction_deg=direction_deg, spread=spread,
                gamma=gamma, min_domain_m=min_domain_m) is None
        except WaveError:
            return False  # a parameter sea() refuses on its own: left to its refusal

    if spectrum == "phillips":
        scaled = wind_speed_mps is not None and math.isfinite(wind_speed_mps) and wind_speed_mps > 0
    else:
        scaled = spectrum in ("jonswap", "pierson-moskowitz") and peak_period_s is not None \
            and math.isfinite(peak_period_s)
    if holds(domain, modes) or not scaled:
        return domain, modes
    if domain_m is None:
        fit = sea_grid(spectrum, peak_period_s, n=modes, spread=spread, direction_deg=direction_deg, gamma=gamma,
                       min_domain_m=min_domain_m, max_n=CHOSEN_MAX_N if n is None else n,
                       wind_speed_mps=wind_speed_mps)
        # sea_grid holds any Hs (the spectrum scales as Hs^2); holds() checks this one's
        if fit is not None and holds(*fit):
            return fit
        return domain, modes
    if CHOSEN_MAX_N > modes and holds(domain, CHOSEN_MAX_N):
        return domain, CHOSEN_MAX_N
    return domain, modes


def grid_problem(spectrum: str, *, significant_height_m: float | None, peak_period_s: float | None,
                 wind_speed_mps: float | None = None, domain_m: float = 200.0, n: int = 64,
                 direction_deg: float = 0.0, spread: float | None = 2.0, gamma: float = 3.3,
                 min_domain_m: float = 1.0) -> tuple[str, str] | None:
    """Why :func:`sea` would refuse to make this sea on this grid, as (the parameter to
    change, the reason), or None: the check a config makes before any sea is built.
    Raises :class:`WaveError` for a parameter :func:`sea` refuses on its own."""
    _, _, variance = mode_variance(spectrum, domain_m, n, direction_deg, significant_height_m, peak_period_s,
                                    wind_speed_mps, spread, gamma)
    return _height_problem(spectrum, variance, significant_height_m, peak_period_s, wind_speed_mps, domain_m, n,
                           direction_deg, spread, gamma, min_domain_m)


def _height_problem(spectrum, variance, significant_height_m, peak_period_s, wind_speed_mps, domain_m, n,
                    direction_deg, spread, gamma, min_domain_m) -> tuple[str, str] | None:
    """Why the grid's modes cannot make the sea asked for, as (the parameter to change,
    the reason), or None if they can: its significant height off by more than
    :data:`HS_TOLERANCE` (Phillips: the square root of the fraction of its variance on the
    grid more than that from 1)."""
    if significant_height_m is None or not significant_height_m > 0:
        return None
    got = _held_height(spectrum, variance, significant_height_m, wind_speed_mps)
    holds = (f"a {domain_m:g} m domain with {n} modes per side (waves {_metres(2 * domain_m / n)} to "
             f"{_metres(domain_m)} m long)")
    if spectrum != "phillips" and not math.isfinite(peak_period_s):
        return "peak_period_s", f"a sea of significant height {significant_height_m:g} m needs a finite peak period"
    if abs(got / significant_height_m - 1.0) <= HS_TOLERANCE:
        return None
    if spectrum == "phillips":
        # Its modes are scaled to the height asked for (sea()), but only those on the grid:
        # a grid holding a fraction f of the spectrum makes another sea, sqrt(f) of its Hs
        # in the wrong waves, rescaled. Held to the same rule as JONSWAP's.
        wavelength = 2 * np.pi * _phillips_small(wind_speed_mps)[0]
        problem = (f"{holds} holds {(got / significant_height_m) ** 2:.3g} of the variance of the Phillips spectrum "
                   f"of a {wind_speed_mps:g} m/s wind (peak wavelength {_metres(wavelength)} m): "
                   f"{1 - got / significant_height_m:.0%} of its Hs off the grid (at most {HS_TOLERANCE:.0%})")
        fit = sea_grid(spectrum, None, n=n, spread=spread, direction_deg=direction_deg, min_domain_m=min_domain_m,
                       wind_speed_mps=wind_speed_mps)
    else:
        wavelength = G * peak_period_s**2 / (2 * np.pi)
        problem = (f"the {spectrum} sea of Hs {significant_height_m:g} m, Tp {peak_period_s:g} s (peak wavelength "
                   f"{_metres(wavelength)} m) on {holds} has Hs {got:.3g} m, {abs(got / significant_height_m - 1):.0%} "
                   f"off (at most {HS_TOLERANCE:.0%})")
        fit = sea_grid(spectrum, peak_period_s, n=n, spread=spread, direction_deg=direction_deg, gamma=gamma,
                       min_domain_m=min_domain_m)
    if fit is not None:
        return "domain_m", problem + f": simulate a {fit[0]:g} m domain with {fit[1]} modes per side"
    short = wavelength < min_domain_m
    problem += (f": no domain of {min_domain_m:g} to {MAX_DOMAIN_M:g} m with at most {MAX_MODES} modes per side "
                f"holds waves this {'short' if short else 'long'}")
    if spectrum == "phillips":
        return "wind_speed_mps", problem + f": {'raise' if short else 'lower'} the wind speed"
    return "peak_period_s", problem


def sea(spectrum: str, *, domain_m: float = 200.0, n: int = 64, seed: int = 0, direction_deg: float = 0.0,
        significant_height_m: float | None = None, peak_period_s: float | None = None,
        wind_speed_mps: float | None = None, spread: float | None = 2.0, gamma: float = 3.3,
        min_domain_m: float = 1.0) -> Sea:
    """The modes of a random sea on an n x n grid over a square of ``domain_m``.

    Parameters
    ----------
    spectrum : "phillips", "jonswap" or "pierson-moskowitz"
    direction_deg : mean direction the waves travel, degrees from +x (east) toward +y.
    significant_height_m, peak_period_s : for JONSWAP and Pierson-Moskowitz; the Phillips
        spectrum takes the height alone, as its scale.
    wind_speed_mps : the Phillips spectrum's wind (L = U^2 / g).
    spread : s of the cos^(2s) spreading (JONSWAP, PM); None for long-crested waves, all
        travelling along ``direction_deg``.
    min_domain_m : the smallest domain a grid named in a refusal may have (the hull's length).

    Raises :class:`WaveError` where the grid cannot hold the spectrum: the modes' significant
    height more than :data:`HS_TOLERANCE` from ``significant_height_m`` (a domain shorter than
    the long waves, a grid coarser than the short ones or than the peak), naming a grid that
    holds it (:func:`sea_grid`) if there is one; for Phillips, whose modes are scaled to
    ``significant_height_m``, the same rule on the fraction of its variance the grid holds.
    """
    direction_deg = _finite("wave direction (deg)", direction_deg)
    spread = _finite("directional spread s", spread, 0.0, lo_open=True, optional=True)
    if spread is not None and spread > 100:
        raise WaveError(f"directional spread s must be at most 100, got {spread:g}")
    gamma = _finite("JONSWAP peak enhancement gamma", gamma, 1.0)
    significant_height_m = _finite("significant wave height (m)", significant_height_m, 0.0, optional=True)
    peak_period_s = _finite("peak period (s)", peak_period_s, 0.0, lo_open=True, optional=True) \
        if peak_period_s != math.inf else peak_period_s  # sea state 0: a calm sea has no peak
    wind_speed_mps = _finite("wind speed (m/s)", wind_speed_mps, 0.0, optional=True)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise WaveError(f"seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(seed)
    kx, ky, variance = mode_variance(spectrum, domain_m, n, direction_deg, significant_height_m, peak_period_s,
                                      wind_speed_mps, spread, gamma)
    problem = _height_problem(spectrum, variance, significant_height_m, peak_period_s, wind_speed_mps, domain_m, n,
                              direction_deg, spread, gamma, min_domain_m)
    if problem:
        raise WaveError(problem[1])
    phase = rng.uniform(0, 2 * np.pi, variance.shape)
    amplitude = np.sqrt(2 * variance) * np.exp(1j * phase)  # eta = Re sum a e^{i(k.x - omega t)}
    if spectrum == "phillips":
        hs = 4 * math.sqrt(0.5 * np.sum(np.abs(amplitude) ** 2))
        amplitude *= significant_height_m / hs if hs > 0 else 0.0
    keep = np.abs(amplitude) > 0
    return Sea(kx[keep], ky[keep], amplitude[keep], float(domain_m), int(n))


def mode_variance(spectrum, domain_m, n, direction_deg, significant_height_m, peak_period_s, wind_speed_mps,
                   spread, gamma):
    """The grid's wavenumbers and each mode's variance on a ``domain_m`` square of ``n``
    modes per side (m^2, the spectrum's density at the mode times the cell dk^2; the
    Phillips spectrum's unscaled): ``(kx, ky, variance)``, (n, n) arrays. The sea
    (:func:`sea`) and the grid checks (:func:`sea_grid`, :func:`grid_problem`) sum these;
    a test may integrate the spectrum independently and compare."""
    kx, ky, dk2 = _grid(domain_m, n)
    k = np.hypot(kx, ky)
    theta = np.arctan2(ky, kx)
    direction = math.radians(direction_deg)
    with np.errstate(divide="ignore", invalid="ignore"):
        if spectrum == "phillips":
            if wind_speed_mps is None or not wind_speed_mps > 0:
                raise WaveError("the Phillips spectrum needs a positive wind speed (m/s)")
            if significant_height_m is None or not significant_height_m >= 0:
                # Its constant A is arbitrary: the wind sets the shape, the height the scale.
                raise WaveError("the Phillips spectrum needs a significant wave height (m) to set its scale")
            L = wind_speed_mps**2 / G
            small = L / 1000.0  # damp waves much shorter than the wind's
            radial = np.exp(-1.0 / (k * L) ** 2) / k**4 * np.exp(-(k * small) ** 2)
            if spread is None:
                # all of each |k|'s energy (the cos^2 integral over the half plane, pi/2)
                # on the one mode along the wind: per unit k, (pi / 2) radial k
                density = _long_crested(0.5 * np.pi * radial * k, kx, ky, direction, dk2)
            else:
                density = radial * np.cos(theta - direction) ** 2
                density[np.cos(theta - direction) < 0] = 0.0
            density[k == 0] = 0.0
        elif spectrum in ("jonswap", "pierson-moskowitz"):
            if significant_height_m is None or peak_period_s is None:
                raise WaveError(f"the {spectrum} spectrum needs a significant wave height and a peak period")
            if not (significant_height_m >= 0 and peak_period_s > 0):
                raise WaveError("significant wave height must be >= 0 m and the peak period > 0 s")
            w = np.sqrt(G * k)
            pm = _omega_spectrum(spectrum, w, significant_height_m, peak_period_s, gamma)
            # S(omega) D(theta) d omega d theta = F(k) dkx dky with d omega / dk = g / (2 omega)
            if spread is None:
                density = _long_crested(pm * G / (2 * w), kx, ky, direction, dk2)  # per unit k
            else:
                density = pm * (G / (2 * w)) / k * _spreading(theta, direction, spread)
            density[k == 0] = 0.0
        else:
            raise WaveError(f"unknown spectrum {spectrum!r}: phillips, jonswap or pierson-moskowitz")
    density = np.nan_to_num(density)
    variance = density * dk2  # per mode, of the one-sided (travelling) field
    return kx, ky, variance


def _long_crested(per_k, kx, ky, direction, dk2):
    """Long-crested waves: the wavenumber spectrum ``per_k`` (variance per unit |k|) on the
    row of modes along ``direction`` only, as a density over the grid (variance / dk^2),
    so that every crest is perpendicular to it."""
    along = np.isclose(np.cos(np.arctan2(ky, kx) - direction), 1.0, atol=1e-12)
    if not along.any():
        raise WaveError("long-crested waves need a direction along a grid axis (0, 90, 180 or 270 degrees)")
    dk = math.sqrt(dk2)
    return np.where(along, per_k * dk / dk2, 0.0)


#: Times per block of :func:`surface_at`'s sum (a block's phases are (128, P, modes)).
SURFACE_BLOCK = 128


def surface_blocks(n_times: int) -> int:
    """How many blocks :func:`surface_at` sums ``n_times`` times in (its progress steps)."""
    return -(-int(n_times) // SURFACE_BLOCK)


def surface_at(sea: Sea, x_m, y_m, t_s, on_block=None) -> np.ndarray:
    """Surface elevation (m) at moving points: ``x_m``, ``y_m`` (T, P) at times ``t_s`` (T,).

    The direct sum over the sea's modes, exact at any point (the FFT grid is the same
    sum at the grid's points). ``on_block(k, blocks)``, if given, is called as block k
    (from 1) of :func:`surface_blocks` begins (a progress bar)."""
    t = np.atleast_1d(np.asarray(t_s, float))
    x = np.asarray(x_m, float).reshape(t.size, -1)
    y = np.asarray(y_m, float).reshape(t.size, -1)
    out = np.empty(x.shape)
    w = sea.omega
    blocks = surface_blocks(t.size)
    for start in range(0, t.size, SURFACE_BLOCK):
        if on_block is not None:
            on_block(start // SURFACE_BLOCK + 1, blocks)
        sl = slice(start, start + SURFACE_BLOCK)
        phase = (x[sl, :, None] * sea.kx + y[sl, :, None] * sea.ky - t[sl, None, None] * w)
        out[sl] = np.real(np.exp(1j * phase) @ sea.amplitude)
    return out


def surface_grid(sea: Sea, t_s: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The surface on the domain's n x n grid at one time, by inverse FFT: (x, y, eta)."""
    n, L = sea.n, sea.domain_m
    spec = np.zeros((n, n), complex)
    ix = np.round(sea.kx / (2 * np.pi / L)).astype(int) % n
    iy = np.round(sea.ky / (2 * np.pi / L)).astype(int) % n
    np.add.at(spec, (iy, ix), sea.amplitude * np.exp(-1j * sea.omega * t_s))
    eta = np.real(np.fft.ifft2(spec) * n * n)
    x = np.arange(n) * L / n
    return x, x.copy(), eta


@dataclass(frozen=True)
class Hull:
    """The boat: bow and stern corners, sailing at ``speed_mps`` along ``heading_deg``."""

    length_m: float = 5.0
    beam_m: float = 2.0
    heading_deg: float = 0.0  # direction of travel, degrees from +x toward +y
    speed_mps: float = 1.0
    start_m: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        for name in ("length_m", "beam_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise WaveError(f"hull {name} must be a positive length, got {v!r}")
        if not math.isfinite(self.speed_mps) or not math.isfinite(self.heading_deg):
            raise WaveError("hull speed and heading must be finite")

    def points(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of bow, starboard stern, port stern at times t: each (T, 3)."""
        t = np.atleast_1d(t_s).astype(float)
        h = math.radians(self.heading_deg)
        fwd, stbd = np.array([math.cos(h), math.sin(h)]), np.array([math.sin(h), -math.cos(h)])
        local = [(self.length_m / 2, 0.0), (-self.length_m / 2, self.beam_m / 2), (-self.length_m / 2, -self.beam_m / 2)]
        centre = np.asarray(self.start_m)[None, :] + self.speed_mps * t[:, None] * fwd[None, :]
        pts = np.stack([centre + a * fwd + b * stbd for a, b in local], axis=1)  # (T, 3, 2)
        return pts[..., 0], pts[..., 1]


def boat_motion(sea: Sea, hull: Hull, t_s, on_block=None) -> dict[str, np.ndarray]:
    """Roll, pitch (deg) and heave (m) of the boat over time, from the plane through the
    surface under its bow and stern corners.

    The hull points become the corners c_1 (bow), c_2 (starboard stern), c_3 (port
    stern) of the model's pose equations in the boat's frame (bow along +y, starboard
    along +x), so the boat's roll and pitch follow Eqs. 7-8 exactly as the platform's do
    and a rig replays them with its rail 1 at the bow. ``on_block``: :func:`surface_at`'s.
    """
    from . import model
    from .design import Design

    if hull.length_m > sea.domain_m or hull.beam_m > sea.domain_m:
        raise WaveError(f"the hull ({hull.length_m:g} x {hull.beam_m:g} m) is larger than the simulated "
                        f"domain ({sea.domain_m:g} m): enlarge the domain")
    t = np.atleast_1d(t_s).astype(float)
    x, y = hull.points(t)
    heights = surface_at(sea, x, y, t, on_block)  # (T, 3)
    L, B = hull.length_m, hull.beam_m
    corners = np.zeros((t.size, 3, 3))
    corners[:, 0, :2] = (0.0, L / 2)
    corners[:, 1, :2] = (B / 2, -L / 2)
    corners[:, 2, :2] = (-B / 2, -L / 2)
    corners[:, :, 2] = heights
    out = model.pose()(corners.reshape(-1, 9).T, np.zeros((3, t.size)), Design(1.0, 1.0).params)
    pose = dict(zip(model.POSE_OUTPUTS, out))
    return {"roll_deg": np.asarray(pose["roll_deg"]).ravel(), "pitch_deg": np.asarray(pose["pitch_deg"]).ravel(),
            "heave_m": heights.mean(axis=1), "surface_m": heights}
