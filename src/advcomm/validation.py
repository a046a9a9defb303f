"""One-line messages for invalid input, naming the offending key and value.

Users mistype params; a pydantic dump of nested errors buries the one fact they need.
"""

from pydantic import ValidationError


class InputFileError(ValueError):
    """A missing, truncated or foreign input file (policy, message log, detector).

    Stage CLIs report every such error as one line with exit code 2, wherever it is
    raised, so readers raise it and stages need no wrapper of their own.
    """


def first_error(err: ValidationError, where: str, within: tuple[str, ...] = ()) -> str:
    """``"<where>: invalid <dotted.key>=<value> (<reason>)"`` for the first error found.

    ``within`` is the path of the validated mapping inside a larger document, so that a
    nested model's error still names the full key (``scenarios.vip.task.comms_range``).
    """
    first = err.errors()[0]
    if not first["loc"]:  # a cross-field rule: its own message names the keys
        prefix = ".".join(within)
        message = first["msg"].removeprefix("Value error, ")
        return f"{where}: {prefix + ': ' if prefix else ''}{message}"
    key = ".".join((*within, *(str(part) for part in first["loc"])))
    reason = "unknown key" if first["type"] == "extra_forbidden" else first["msg"]
    value = first.get("input")
    if first["type"] == "missing":
        return f"{where}: missing {key}"
    return f"{where}: invalid {key}={value!r} ({reason})"
