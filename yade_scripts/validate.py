"""Input checking shared by every entry point.

An InputError carries one line naming the field, the value and the allowed range;
`cli_main` turns it into that line on stderr and exit status 2, with no traceback.
"""
import argparse
import math
import sys


class InputError(ValueError):
    """Bad user input: the message is one line naming field, value and allowed range."""


def number(field, value, lo=None, hi=None, lo_open=False, hi_open=False, integer=False):
    """Return `value` as float (or int) if within [lo, hi] (open ends if *_open); else raise."""
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (integer and not isinstance(value, int)):
        if isinstance(value, str):
            try:
                value = int(value) if integer else float(value)
            except ValueError:
                raise InputError(f"{field}: {value!r} is not {kind}{_range(lo, hi, lo_open, hi_open)}") from None
        else:
            raise InputError(f"{field}: {value!r} is not {kind}{_range(lo, hi, lo_open, hi_open)}")
    if not integer and not math.isfinite(value):
        raise InputError(f"{field}: {value!r} is not finite{_range(lo, hi, lo_open, hi_open)}")
    bad = ((lo is not None and (value <= lo if lo_open else value < lo))
           or (hi is not None and (value >= hi if hi_open else value > hi)))
    if bad:
        raise InputError(f"{field}: {value!r} is out of range{_range(lo, hi, lo_open, hi_open)}")
    return int(value) if integer else float(value)


def _range(lo, hi, lo_open, hi_open):
    if lo is None and hi is None:
        return ""
    left = ("(" if lo_open else "[") + ("-inf" if lo is None else f"{lo:g}")
    right = ("inf" if hi is None else f"{hi:g}") + (")" if hi_open else "]")
    return f" (allowed {left}, {right})"


def choice(field, value, allowed):
    """Return `value` if it is one of `allowed`; else raise."""
    if value not in allowed:
        raise InputError(f"{field}: {value!r} is not one of {', '.join(map(str, allowed))}")
    return value


def flag(field, value):
    """Return `value` if it is a boolean; else raise."""
    if not isinstance(value, bool):
        raise InputError(f"{field}: {value!r} is not true or false")
    return value


def known_keys(section, table, allowed):
    """Raise if `table` (a dict) has keys outside `allowed`."""
    if not isinstance(table, dict):
        raise InputError(f"{section}: expected a table, got {type(table).__name__}")
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise InputError(f"{section}.{unknown[0]}: unknown key (allowed: {', '.join(sorted(allowed))})")


def cli_main(main):
    """Run `main()`; an InputError becomes one line on stderr and exit status 2, a RuntimeError
    (unstable or unfinished run) one line and exit status 3."""
    try:
        code = main()
    except InputError as err:
        sys.stderr.write(f"error: {err}\n")
        sys.stderr.flush()
        raise SystemExit(2)
    except RuntimeError as err:  # a run that went unstable or could not finish says so
        sys.stderr.write(f"error: {err}\n")
        sys.stderr.flush()
        raise SystemExit(3)
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        raise SystemExit(130)
    raise SystemExit(code or 0)


class ArgumentParser(argparse.ArgumentParser):
    """argparse whose errors are an InputError (one line, exit status 2 under cli_main)."""

    def error(self, message):
        raise InputError(message)
