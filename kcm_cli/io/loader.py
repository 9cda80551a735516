"""Reading a mechanism file (docs/format.md) into a validated `Mechanism`.

The file size is checked before anything is read; the text is composed into YAML nodes
with bounded work (`yamlcompose`), then walked section by section — parameters, links,
base, joints (`sections`) — with a `NodeReader` that records every bad node instead of
stopping at the first. The allowed keys of each section and the joint types are read from
the JSON Schema (`schema.key_sets`).

Validation collects every problem and then raises one `MechanismError`, each problem one
line ``FILE:LINE:COL: path: message``, in file order. The path names the offending node
(``joints[2].links``, ``parameters.d0.value``); for a missing key it is the key's path,
at the position of the mapping that lacks it; ``$`` is the whole document.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Union

from kcm_cli.io.model import Mechanism, MechanismError
from kcm_cli.io.reader import IDENTIFIER, NodeReader, printable
from kcm_cli.io.sections import (JOINT_KEYS, JOINT_TYPES, LINK_KEYS, MAX_JOINTS, MAX_LINKS,
                                 PARAMETER_KEYS, REQUIRED_TOP_KEYS, RESERVED_NAMES,
                                 RESERVED_PREFIXES, TOP_KEYS, Sections)
from kcm_cli.io.yamlcompose import compose

__all__ = ["load_mechanism", "load_mechanism_text", "format_problems", "MAX_BYTES",
           "MAX_LINKS", "MAX_JOINTS", "TOP_KEYS", "REQUIRED_TOP_KEYS", "PARAMETER_KEYS",
           "LINK_KEYS", "JOINT_KEYS", "JOINT_TYPES", "RESERVED_NAMES", "RESERVED_PREFIXES",
           "IDENTIFIER"]

# A mechanism file is a few kilobytes; PyYAML's pure-Python scanner needs about 0.5 s for
# 256 KiB of anything, so that is the limit (generous, and still quick to refuse).
MAX_BYTES = 256 * 1024

def load_mechanism(path: Union[str, os.PathLike]) -> Mechanism:
    """The mechanism of the YAML file at `path`.

    The size is checked before reading and at most MAX_BYTES + 1 bytes are read, so a huge
    file (or a device that never ends) is refused at once.

    Parameters
    ----------
    path : str or os.PathLike
        A mechanism file (docs/format.md).

    Returns
    -------
    Mechanism
        The validated mechanism, every node's place kept for messages.

    Raises
    ------
    MechanismError
        Every problem of the file, one ``FILE:LINE:COL: path: message`` line each.

    Examples
    --------
    >>> mech = load_mechanism("mechanisms/rrrp.yaml")
    >>> mech.name, [p.name for p in mech.parameters], mech.base
    ('RRRP linkage', ['d0', 'l1', 'l2', 'd3'], 'ground')
    """
    filename = os.fspath(path)
    try:
        if os.stat(filename).st_size > MAX_BYTES:
            _fail(filename, f"file too large (the limit is {MAX_BYTES} bytes)")
        data = _read(filename)
    except OSError as err:
        _fail(filename, f"cannot read file: {err.strerror or err}")
    return load_mechanism_text(data, filename)


def load_mechanism_text(text: Union[str, bytes], filename: str = "<string>") -> Mechanism:
    """The mechanism of YAML `text`; like `load_mechanism`, for text already in memory.

    Parameters
    ----------
    text : str or bytes
        The file's content (bytes are read as UTF-8).
    filename : str
        The name used in messages; its stem is the default `Mechanism.name`.

    Returns
    -------
    Mechanism

    Raises
    ------
    MechanismError
        Every problem found, one ``FILE:LINE:COL: path: message`` line each.

    Examples
    --------
    >>> m = load_mechanism_text("links: [ground, bar]\\nbase: ground\\njoints:\\n"
    ...     "  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}\\n", "pin.yaml")
    >>> m.name, m.mobile_links, m.joints[0].name
    ('pin', ('bar',), 'J0')
    """
    if len(text) > MAX_BYTES:
        _fail(filename, f"file too large (the limit is {MAX_BYTES} bytes)")
    if isinstance(text, bytes):
        text = _decode(text, filename)
    elif len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        _fail(filename, f"file too large (the limit is {MAX_BYTES} bytes)")
    reader = NodeReader(filename)
    root, refusal = compose(text)
    if refusal is not None:
        reader.add(refusal[0], "$", refusal[1])
    stem = printable(Path(filename).stem)  # the default name: a file name may be any bytes
    mechanism = Sections(reader).mechanism(root, stem) if root is not None else None
    if reader.problems or mechanism is None:
        raise MechanismError(reader.sorted_problems())
    return mechanism


def _read(filename: str) -> bytes:
    """At most MAX_BYTES + 1 bytes of the file. Opened without blocking: a FIFO that no
    process writes to reads as empty (an "empty file"), instead of waiting forever; a
    directory or socket is refused by the system's own error."""
    fd = os.open(filename, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        if stat.S_ISDIR(os.fstat(fd).st_mode):
            raise IsADirectoryError(21, "Is a directory")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)  # a writer that is there is waited for
        chunks, size = [], 0
        while size <= MAX_BYTES:
            chunk = os.read(fd, MAX_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)


def format_problems(err: MechanismError) -> str:
    """Every problem of `err`, one line each, as the CLI prints them (then exits 2)."""
    return "\n".join(err.problems)


def _fail(filename: str, message: str, line: int = 1, col: int = 1):
    raise MechanismError([printable(f"{filename}:{line}:{col}: $: {message}")])


def _decode(data: bytes, filename: str) -> str:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        col = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        _fail(filename, f"not UTF-8 text (byte 0x{data[err.start]:02x})", line, col)
    return text[1:] if text.startswith("\ufeff") else text


