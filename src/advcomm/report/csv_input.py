"""The report's CSV inputs read with the columns they must have and finite numbers: a
bad file is one line naming it (exit 2), never a traceback half-way through a report."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from advcomm.validation import InputFileError


def read_checked(path: Path, columns: Sequence[str], numbers: Collection[str]) -> pd.DataFrame:
    """``path`` as a frame holding ``columns``; those of them in ``numbers`` finite."""
    try:
        frame = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InputFileError(f"{path}: unreadable ({err.__class__.__name__})") from None
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise InputFileError(f"{path}: missing columns {missing}")
    checked = [c for c in columns if c in numbers]
    values = frame[checked].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    if not np.isfinite(values).all():
        raise InputFileError(f"{path}: non-finite values in {checked}")
    return frame
