"""Message-log files: a compressed ``.npz`` with a format marker, read back with a schema check.

The file is a zip of ``.npy`` entries, as ``np.savez_compressed`` writes, so
``np.load(path)`` opens it anywhere. It is written entry by entry with a fixed zip
timestamp, so identical logs give byte-identical files (``np.savez_compressed`` stamps
each entry with the current time), and atomically (temp file, then rename), so a kill
never leaves half a log. Nothing is pickled: roles are a fixed-width unicode array and the
metadata a JSON string. Each landmark kind is one more entry, ``landmarks/<kind>``, and
each event counter one more, ``events/<name>``, so a new scenario's landmarks and
counters need no new format.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np

from advcomm.messages.schema import ARRAY_FIELDS, MessageLog, MessageLogError, metadata_json

FORMAT = "advcomm-message-log"
# 2: landmark positions per step (version 1 logs cannot draw the task); 3: each episode's
# event counters per agent (version 2 logs cannot say what a return is made of)
VERSION = 3
MARKER = f"{FORMAT}/{VERSION}"

# Entries in file order: the marker first, so a foreign zip is rejected before anything else.
# The landmark entries, one per kind and sorted by kind, follow them, then the counters'.
ENTRIES = ("format", "metadata", "roles", *(name for name, _, _ in ARRAY_FIELDS))
LANDMARK_ENTRY = "landmarks/"
EVENT_ENTRY = "events/"
NAMED_ENTRIES = (LANDMARK_ENTRY, EVENT_ENTRY)  # the prefixes of entries a log names itself

# Zip's earliest representable time: a constant, so the bytes depend on the log alone.
_ZIP_DATE_TIME = (1980, 1, 1, 0, 0, 0)


def write_log(path: str | os.PathLike, log: MessageLog) -> None:
    """Write ``log`` to ``path`` (parents created), replacing it atomically."""
    if not isinstance(log, MessageLog):
        raise TypeError(f"write_log expects a MessageLog, got {type(log).__name__}")
    path = Path(path)
    entries: dict[str, np.ndarray] = {
        "format": np.array(MARKER),
        "metadata": np.array(metadata_json(log.metadata)),
        "roles": np.array(log.roles, dtype=np.str_),
    }
    for name, _, _ in ARRAY_FIELDS:
        entries[name] = getattr(log, name)
    for kind, positions in log.landmarks.items():
        entries[LANDMARK_ENTRY + kind] = positions
    for name, counts in log.events.items():
        entries[EVENT_ENTRY + name] = counts

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "wb") as fh:
            with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_DEFLATED) as archive:
                for name, value in entries.items():
                    info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_DATE_TIME)
                    info.compress_type = zipfile.ZIP_DEFLATED  # zlib default level
                    info.external_attr = 0o644 << 16
                    # force_zip64: the size is unknown while streaming (as numpy does).
                    with archive.open(info, "w", force_zip64=True) as entry:
                        array = np.asarray(value, order="C")  # one layout: same bytes
                        np.lib.format.write_array(entry, array, allow_pickle=False)
            fh.flush()
            os.fsync(fh.fileno())
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def read_log(path: str | os.PathLike) -> MessageLog:
    """Read and check a message log; any problem is a one-line :class:`MessageLogError`."""
    path = Path(path)
    if not path.is_file():
        raise MessageLogError(
            f"message log not found: {path} (run the stage that collects it first)"
        )
    try:
        archive = np.load(path, allow_pickle=False)
    except Exception as err:  # zipfile, zlib, numpy and OS errors for truncated/foreign files
        raise MessageLogError(
            f"{path}: not a readable message log, truncated or corrupt ({_reason(err)})"
        ) from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise MessageLogError(f"{path}: not a message log (a single .npy array, not an .npz)")
    with archive:
        entries = _read_entries(path, archive)

    metadata_text = entries["metadata"]
    if metadata_text.shape != () or metadata_text.dtype.kind != "U":
        raise MessageLogError(
            f"{path}: field 'metadata' must be a JSON string, got {_array_text(metadata_text)}"
        )
    try:
        metadata = json.loads(str(metadata_text))
    except json.JSONDecodeError as err:
        raise MessageLogError(f"{path}: field 'metadata' is not valid JSON ({err})") from None
    roles = entries["roles"]
    if roles.ndim != 1 or roles.dtype.kind != "U":
        raise MessageLogError(
            f"{path}: field 'roles' must be a 1-d unicode array [agents], got {_array_text(roles)}"
        )
    arrays = {name: entries[name] for name, _, _ in ARRAY_FIELDS}
    landmarks, events = (
        {
            name.removeprefix(prefix): value
            for name, value in entries.items()
            if name.startswith(prefix)
        }
        for prefix in NAMED_ENTRIES
    )
    try:
        return MessageLog(
            roles=tuple(str(r) for r in roles),
            metadata=metadata,
            landmarks=landmarks,
            events=events,
            **arrays,
        )
    except MessageLogError as err:
        raise MessageLogError(f"{path}: {err}") from None


def _read_entries(path: Path, archive: np.lib.npyio.NpzFile) -> dict[str, np.ndarray]:
    names = set(archive.files)
    if "format" not in names:
        raise MessageLogError(f"{path}: not an advcomm message log (no 'format' entry)")
    marker = _read_entry(path, archive, "format")
    text = str(marker) if marker.shape == () and marker.dtype.kind == "U" else None
    if text != MARKER:
        if text is not None and text.startswith(FORMAT + "/"):
            raise MessageLogError(
                f"{path}: message log format {text!r} is not supported "
                f"(this reader reads {MARKER!r}; regenerate the log with dvc repro)"
            )
        shown = repr(text) if text is not None else _array_text(marker)
        raise MessageLogError(
            f"{path}: not an advcomm message log (format marker {shown}, expected {MARKER!r})"
        )
    missing = [name for name in ENTRIES if name not in names]
    if missing:
        raise MessageLogError(f"{path}: missing field(s) {', '.join(missing)}")
    named = sorted(name for name in names if name.startswith(NAMED_ENTRIES))
    unexpected = sorted(names.difference(ENTRIES).difference(named))
    if unexpected:
        raise MessageLogError(
            f"{path}: unexpected field(s) {', '.join(unexpected)} for format {MARKER!r}"
        )
    return {name: _read_entry(path, archive, name) for name in (*ENTRIES, *named)}


def _read_entry(path: Path, archive: np.lib.npyio.NpzFile, name: str) -> np.ndarray:
    try:
        return archive[name]
    except Exception as err:  # BadZipFile (CRC), zlib.error, ValueError (header, pickle)
        raise MessageLogError(f"{path}: field {name!r} is unreadable ({_reason(err)})") from None


def _reason(err: BaseException) -> str:
    cls = err.__class__
    name = cls.__name__ if cls.__module__ == "builtins" else f"{cls.__module__}.{cls.__name__}"
    text = str(err).strip().splitlines()
    return f"{name}: {text[0]}" if text else name


def _array_text(array: np.ndarray) -> str:
    return f"dtype {array.dtype}, shape {array.shape}"
