"""Files that are never left half-written: write to a temporary file beside the target,
then rename it over the target (an atomic replace on POSIX file systems)."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path


def public_mode(path) -> None:
    """Give a file made by mkstemp (mode 0600) the permissions a plain open() would."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path beside `path`; on a clean exit it replaces `path`, on an
    error it is removed and `path` is left as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=suffix if suffix is not None else path.suffix,
                               dir=path.parent)
    os.close(fd)
    public_mode(tmp)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_json(path, obj, indent: int = 2) -> None:
    """Write `obj` as JSON (strict: NaN or infinity raise) atomically."""
    text = json.dumps(obj, indent=indent, allow_nan=False) + "\n"
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            fh.write(text)


def save_figure(fig, path, dpi: int = 120) -> None:
    """Save a matplotlib figure as PNG atomically, then close it (also on an error)."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    try:
        with atomic_path(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=dpi)
    finally:
        plt.close(fig)
