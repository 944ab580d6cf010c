"""File checks shared by the readers and writers."""

from __future__ import annotations

from pathlib import Path

__all__ = ["check_file", "check_folder"]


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
