"""Message logs: what every agent transmitted over consecutive steps (schema, file I/O)."""

from advcomm.messages.log_file import FORMAT, MARKER, VERSION, read_log, write_log
from advcomm.messages.schema import REQUIRED_METADATA, MessageLog, MessageLogError

__all__ = [
    "FORMAT",
    "MARKER",
    "REQUIRED_METADATA",
    "VERSION",
    "MessageLog",
    "MessageLogError",
    "read_log",
    "write_log",
]
