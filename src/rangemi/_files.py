"""File checks shared by every reader and writer: clear errors, nothing overwritten unasked.

* :func:`check_file` — an input file must exist (``FileNotFoundError`` names it);
* :func:`check_folder` — the folder an output goes into must exist;
* :func:`refuse_overwrite` — the one refuse-to-overwrite rule of rangemi: every
  command and every function that writes files calls it before computing
  anything, so that an existing result is never replaced without ``force``
  (``--force`` on the command line).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["check_file", "check_folder", "refuse_overwrite"]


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
    """The folder that ``path`` will be written into must exist."""
    path = Path(path)
    if not path.parent.is_dir():
        raise FileNotFoundError(f"folder {path.parent} does not exist; create it first")
    return path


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
