"""The numpydoc entries that many trials share, written once, with their ranges taken from the
constants that the checks use (``validate``, ``units``), so that a docstring cannot drift from them.

A docstring names an entry on a line of its own, ``{{ship}}``; :func:`shared_doc` puts the entry's
text there, at that line's indentation.
"""
import re
from collections.abc import Callable
from typing import TypeVar

from .simulate import ATOL, RTOL
from .steady_hold import MAX_HOLD_LV, STEADY_TOL_PRIME, STEADY_WINDOW_LV, WINDOW_RANGE_LV
from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_SPEED_KN, MIN_SPEED_KN
from .validate import ATOL_RANGE, RATE_RANGE_DEG_S, RTOL_RANGE, SAMPLE_RANGE_S

Function = TypeVar("Function", bound=Callable)


def _g(x: float, spec: str = "g") -> str:
    """Return x formatted with spec, without a leading zero in the exponent (1e-6, not 1e-06)."""
    return re.sub(r"e([+-])0(\d)", r"e\1\2", f"{x:{spec}}").replace("e+", "e")


ENTRIES = {
    "ship": """\
ship : Ship or None, optional
    The ship (from ``load_ship`` or ``modified``); None, the default, is the course's VLCC.""",
    "ship_or_none": """\
ship : Ship or None
    The ship (from ``load_ship`` or ``modified``); None is the course's VLCC.""",
    "speed_kn": f"""\
speed_kn : float, optional
    Approach (command) speed in knots, {MIN_SPEED_KN:g} to {MAX_SPEED_KN:g} kn; default 15.""",
    "rate_deg_s": f"""\
rate_deg_s : float or None, optional
    Rudder rate of the steering gear in deg/s, {_g(RATE_RANGE_DEG_S[0])} to {_g(RATE_RANGE_DEG_S[1])}; default \
{DEFAULT_RUDDER_RATE_DEG_S:g}. None moves the rudder
    instantaneously.""",
    "tolerances": f"""\
rtol, atol : float, optional
    Relative ({_g(RTOL_RANGE[0])} to {_g(RTOL_RANGE[1])}) and absolute ({_g(ATOL_RANGE[0])} to \
{_g(ATOL_RANGE[1])}) tolerances of the integrator (RK45);
    defaults {_g(RTOL)} and {_g(ATOL)}.""",
    "environment": """\
environment : Environment or None, optional
    A uniform current and a steady wind (docs/model.md §15); None, the default, is calm water.""",
    "window_s": f"""\
window_s : float or None, optional
    Steadiness window in s, {WINDOW_RANGE_LV[0]:g} to {WINDOW_RANGE_LV[1]:g} L/V (L/V: the time to sail one ship \
length, 45.3 s
    for the VLCC at 15 kn); None, the default, is {STEADY_WINDOW_LV:g} L/V (about 300 s at 15 kn).""",
    "steady_tol_deg_s": f"""\
tol_deg_s : float or None, optional
    Steady: the yaw rate stays within this band (deg/s, 1e-7 to 0.1) over the whole window; None,
    the default, is {_g(STEADY_TOL_PRIME, '.1e')} in r' = r L / V (0.0002 deg/s at 15 kn).""",
    "max_hold_s": f"""\
max_hold_s : float or None, optional
    A hold not steady after this long (s, one window to {4 * MAX_HOLD_LV:g} L/V) is kept with
    ``steady = False``; None, the default, is {MAX_HOLD_LV:g} L/V.""",
    "trial_raises": """\
InputError
    For an argument outside its range (the message names it, its value and the range), or a
    trial that cannot be completed with these settings (the message says why).
ModelValidityError
    If the run leaves the model's range of validity (u <= 0).""",
}

# The settings that follow the first three parameters of the spiral and the pull-out, in their order.
ENTRIES["hold_settings"] = "\n".join([
    ENTRIES["rate_deg_s"], ENTRIES["window_s"], ENTRIES["steady_tol_deg_s"], ENTRIES["max_hold_s"],
    f"sample_s : float, optional\n    Sampling interval of ``series`` in s, {SAMPLE_RANGE_S[0]:g} to "
    f"{SAMPLE_RANGE_S[1]:g}; default 5.", ENTRIES["tolerances"], ENTRIES["environment"]])

_PLACE = re.compile(r"^(?P<indent>[ \t]*)\{\{(?P<name>\w+)\}\}[ \t]*$", re.MULTILINE)


def fill(doc: str, entries: dict[str, str] | None = None) -> str:
    """Return doc with each ``{{name}}`` line replaced by the entry's text, indented like that line.

    Parameters
    ----------
    doc : str
        A docstring.
    entries : dict of str to str or None, optional
        The entries by name; None, the default, is :data:`ENTRIES`.

    Returns
    -------
    str
        The docstring with its entries filled in.

    Raises
    ------
    KeyError
        For a ``{{name}}`` that names no entry (at import: a typo cannot pass unseen).

    Examples
    --------
    >>> print(fill("Parameters\\n    {{speed_kn}}").splitlines()[1])
        speed_kn : float, optional
    """
    table = ENTRIES if entries is None else entries

    def put(match: re.Match) -> str:
        indent = match["indent"]
        return "\n".join(indent + line if line else line for line in table[match["name"]].splitlines())
    return _PLACE.sub(put, doc)


def shared_doc(function: Function) -> Function:
    """Return function with its docstring's ``{{name}}`` entries filled in (see :func:`fill`).

    Parameters
    ----------
    function : callable
        A function whose docstring names shared entries.

    Returns
    -------
    callable
        The same function, its ``__doc__`` filled in.
    """
    if function.__doc__:
        function.__doc__ = fill(function.__doc__)
    return function
