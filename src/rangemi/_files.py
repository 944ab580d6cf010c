"""File checks shared by every reader and writer: clear errors, nothing overwritten unasked.

* :func:`check_file` — an input file must exist (``FileNotFoundError`` names it);
* :func:`check_folder` — the folder an output goes into must exist and be writable;
* :func:`check_writable` — a folder that may not exist yet can be created and
  written into (the output folders of ``explore``, ``compare``, ``bench``);
* :func:`refuse_overwrite` — the one refuse-to-overwrite rule of rangemi: every
  command and every function that writes files calls it before computing
  anything, so that an existing result is never replaced without ``force``
  (``--force`` on the command line);
* :func:`check_finite` — nothing non-finite is written as a result.

Commands run these checks *before* computing, so that a bad output path
costs nothing.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["check_file", "check_finite", "check_folder", "check_writable", "refuse_overwrite"]


def check_file(path, what: str = "map file") -> Path:
    """``path`` as a Path that names an existing file.

    Raises
    ------
    FileNotFoundError
        Nothing is there (the message names ``what`` and the path).
    ValueError
        Something that is not a file (a folder) is there.
    """
    path = Path(path)
    if not path.is_file():
        if path.exists():
            raise ValueError(f"{path} is not a file")
        raise FileNotFoundError(f"{what} not found: {path}")
    return path


def check_folder(path) -> Path:
    """The folder that ``path`` will be written into must exist and be writable.

    Raises
    ------
    FileNotFoundError
        The folder does not exist.
    ValueError
        It is not writable.
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise FileNotFoundError(f"folder {path.parent} does not exist; create it first")
    _check_access(path.parent, path)
    return path


def _check_access(folder: Path, target: Path) -> None:
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(
            f"cannot write {target}: folder {folder} is not writable; choose another output"
        )


def check_writable(folder) -> Path:
    """``folder`` is a folder, or can be created as one, and can be written into.

    Walks up to the nearest part of the path that exists, which must be a
    writable folder: ``-o results/run1`` is fine where ``results`` does not
    exist yet, not where ``results`` is a file.

    Raises
    ------
    ValueError
        A file stands where a folder is needed, or the folder is not writable.
    """
    folder = Path(folder)
    probe = folder
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        raise ValueError(
            f"cannot create the folder {folder}: {probe} is a file, not a folder; choose "
            "another output"
        )
    _check_access(probe, folder)
    return folder


def check_finite(values, what: str, path) -> None:
    """Refuse to write ``values`` (an array) to ``path`` if any is NaN or infinite.

    A NaN or an infinity in a result is a computation that failed, not a
    value: nothing is written, and the message says how many there are.

    Raises
    ------
    ValueError
        Naming ``what``, the count and the file not written.
    """
    import numpy as np

    array = np.asarray(values)
    bad = int(array.size - np.count_nonzero(np.isfinite(array)))
    if bad:
        raise ValueError(
            f"{what} holds {bad} non-finite value(s) (NaN or inf) of {array.size}; {path} was "
            "not written. Check the map's resolution and the sensor settings"
        )


def refuse_overwrite(paths, force: bool) -> list[Path]:
    """The output ``paths`` as Paths, refusing any that exists unless ``force``.

    Parameters
    ----------
    paths : iterable of str or Path
        Every file a call is about to write.
    force : bool
        Replace existing files (``--force`` / ``force=True``).

    Raises
    ------
    FileExistsError
        A file exists and ``force`` is False (the message names it and the fix).
    IsADirectoryError
        A folder stands where a file would be written, ``force`` or not.
    """
    paths = [Path(p) for p in paths]
    for path in paths:
        if path.is_dir():
            raise IsADirectoryError(f"{path} is a folder; give a file name")
        if path.exists() and not force:
            raise FileExistsError(
                f"{path} exists; pass --force (force=True) to overwrite it, or choose "
                "another output"
            )
    return paths
