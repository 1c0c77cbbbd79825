"""Writing a file whole or not at all, for every layer that writes one (the figures and
animations; the sweep store has its own, stricter ``segslip.sweep._files``).

Plain Python (no numpy): a writer that fails part way (a full disk, an interrupt)
leaves neither a truncated file nor its temporary behind, and a file already at the
path stays as it was until the new one is complete.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Iterator


@contextlib.contextmanager
def written_whole(path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; renamed onto ``path`` when the block
    ends normally, removed when it raises.

    The temporary keeps ``path``'s suffix (matplotlib and Pillow choose the format by it)
    and is hidden (a leading dot) and named by the process, so two writers do not share it.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     target = Path(folder) / "a.txt"
    ...     with written_whole(target) as tmp:
    ...         _ = tmp.write_text("whole")
    ...     sorted(p.name for p in Path(folder).iterdir()), target.read_text()
    (['a.txt'], 'whole')
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)  # a rename replaces a link at path, it does not write through it
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
