"""Bounded YAML composition: text in, a tree of YAML nodes (or why there is none) out.

This is the only module that imports yaml. The file is *composed* into YAML nodes with
PyYAML's safe machinery, never constructed into Python objects, so every node keeps its
line and column and nothing in the file can run code. Hostile input is refused early and
with bounded memory: while composing, the nesting depth, the number of nodes and the size
that aliases expand to are all limited (a "billion laughs" is a few dozen nodes until
something walks it).
"""
from __future__ import annotations

from typing import Dict, Optional, Tuple

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

__all__ = ["MappingNode", "Node", "ScalarNode", "SequenceNode", "KNOWN_TAGS", "Mark",
           "compose", "kind", "short_tag", "is_merge_key", "yaml_bool", "yaml_int",
           "yaml_float"]

MAX_DEPTH = 20  # nesting of collections; the format needs 6
MAX_NODES = 20_000  # nodes composed (a 3-RPR file has about 200)
MAX_EXPANDED = 50_000  # nodes reachable from the root, aliases counted each time used
MAX_ALIASES = 1_000

_TAG = "tag:yaml.org,2002:"
_SEQ, _MAP = _TAG + "seq", _TAG + "map"
KNOWN_TAGS = frozenset(_TAG + t for t in (
    "str", "int", "float", "bool", "null", "seq", "map", "timestamp", "binary", "merge",
    "set", "omap", "pairs"))

Mark = yaml.Mark
Refusal = Tuple[Optional[yaml.Mark], str]  # where (None: the start), and why
_CONSTRUCTOR = yaml.constructor.SafeConstructor()  # scalars only: it never builds objects


class _Refused(Exception):
    """Raised while composing when the input exceeds a limit: stops the parse at once."""

    def __init__(self, mark, message: str, prefix: str = "refused"):
        super().__init__(message)
        self.mark = mark
        self.message = message
        self.prefix = prefix


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe composer, counting as it goes (only `compose_node` is extended).

    Every node's expanded size (itself plus everything reachable under it, an aliased
    subtree counted each time it is used) is known once it is composed, so an alias bomb
    is refused before anything walks it, and a recursive alias (``&a [*a]``) is refused
    because its size is asked for before it is known.
    """

    def __init__(self, text: str):
        super().__init__(text)
        self._depth = 0
        self._nodes = 0
        self._aliases = 0
        self._sizes: Dict[int, int] = {}

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise _Refused(event.start_mark, f"more than {MAX_ALIASES} aliases")
            node = super().compose_node(parent, index)
            if id(node) not in self._sizes:
                raise _Refused(event.start_mark, f"recursive alias '*{event.anchor}'")
            return node
        event = self.peek_event()
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise _Refused(event.start_mark, f"more than {MAX_NODES} YAML nodes")
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise _Refused(event.start_mark, f"nested deeper than {MAX_DEPTH} levels")
        node = super().compose_node(parent, index)
        self._depth -= 1
        _check_tag(node)
        size = 1
        if isinstance(node, SequenceNode):
            size += sum(self._sizes[id(child)] for child in node.value)
        elif isinstance(node, MappingNode):
            size += sum(self._sizes[id(k)] + self._sizes[id(v)] for k, v in node.value)
        if size > MAX_EXPANDED:
            raise _Refused(node.start_mark,
                           f"aliases expand to more than {MAX_EXPANDED} nodes")
        self._sizes[id(node)] = size
        return node


_BAD_TAG = "bad YAML tag"
_SCALAR_TAGS = frozenset(_TAG + t for t in ("str", "int", "float", "bool", "null",
                                             "timestamp", "binary", "merge"))
_SEQ_TAGS = frozenset({_SEQ, _TAG + "omap", _TAG + "pairs"})
_MAP_TAGS = frozenset({_MAP, _TAG + "set"})
_CONSTRUCT = {"int": "construct_yaml_int", "float": "construct_yaml_float",
              "bool": "construct_yaml_bool", "null": "construct_yaml_null",
              "timestamp": "construct_yaml_timestamp", "binary": "construct_yaml_binary"}


def _check_tag(node: Node) -> None:
    """A node whose YAML tag does not fit it is refused where it is written.

    A standard tag must suit the node's shape (``!!map xy``, a scalar tagged as a mapping,
    is refused), and an explicitly tagged scalar must be what its tag says by YAML's own
    rules (``!!int "abc"``, ``!!float "."``, ``!!bool maybe`` are refused), so that no
    reader later meets a value its tag cannot construct. Unknown tags (``!python/...``)
    are left to the reader, which names them in its message.
    """
    tag = node.tag
    if tag not in KNOWN_TAGS:
        return
    name = short_tag(tag)
    if isinstance(node, ScalarNode):
        if tag in _SEQ_TAGS or tag in _MAP_TAGS:
            raise _Refused(node.start_mark, f"tag '{name}' on a scalar", _BAD_TAG)
        method = _CONSTRUCT.get(tag[len(_TAG):])
        if method is None:
            return
        if len(node.value) > 64 and method in ("construct_yaml_int", "construct_yaml_float"):
            return  # the reader refuses long numbers itself, before converting them
        try:
            getattr(_CONSTRUCTOR, method)(node)
        except Exception:  # noqa: BLE001 - PyYAML raises what the conversion raises
            raise _Refused(node.start_mark, f"'{_shown(node.value)}' is not a valid "
                                            f"'{name}' value", _BAD_TAG) from None
    elif isinstance(node, SequenceNode):
        if tag not in _SEQ_TAGS:
            raise _Refused(node.start_mark, f"tag '{name}' on a list", _BAD_TAG)
    elif isinstance(node, MappingNode):
        if tag not in _MAP_TAGS:
            raise _Refused(node.start_mark, f"tag '{name}' on a mapping", _BAD_TAG)


def _shown(text: str) -> str:
    """A scalar's text for a message: one line, printable, at most 40 characters."""
    text = "".join(c if c.isprintable() else f"\\x{ord(c):02x}" for c in " ".join(text.split()))
    return text if len(text) <= 40 else text[:37] + "..."


def compose(text: str) -> Tuple[Optional[Node], Optional[Refusal]]:
    """The root node of `text` and None, or None and (where, why) there is no root:
    ``refused: ...`` past a limit, ``not valid YAML: ...``, or ``empty file``."""
    loader = None
    try:
        loader = _BoundedLoader(text)
        root = loader.get_single_node()
    except _Refused as err:
        return None, (err.mark, f"{err.prefix}: {err.message}")
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        what = err.problem or err.context or "unreadable"
        if err.context and err.problem == "second occurrence":  # a duplicate anchor
            what = err.context.split(";")[0]
        elif err.context and what.startswith("but "):  # the context says what was due
            what = f"{err.context}, {what}"
        return None, (mark, f"not valid YAML: {what}")
    except yaml.reader.ReaderError as err:
        before = text[: err.position]
        line, col = before.count("\n"), err.position - (before.rfind("\n") + 1)
        char = err.character if isinstance(err.character, int) else ord(err.character)
        return None, (yaml.Mark("", 0, line, col, None, None),
                      f"not valid YAML: unacceptable character #x{char:04x}: {err.reason}")
    except RecursionError:
        return None, (None, "refused: nested too deeply")
    except yaml.YAMLError as err:
        return None, (None, f"not valid YAML: {err}")
    finally:
        if loader is not None:
            loader.dispose()
    if root is None:
        return None, (None, "empty file")
    return root, None


def kind(node: Node) -> str:
    """What a node holds: 'map', 'seq', 'str', 'int', 'float', 'bool', 'null' or a tag."""
    if isinstance(node, MappingNode):
        return "map" if node.tag == _MAP else node.tag
    if isinstance(node, SequenceNode):
        return "seq" if node.tag == _SEQ else node.tag
    return node.tag[len(_TAG):] if node.tag.startswith(_TAG) else node.tag


def short_tag(tag: str) -> str:
    """A tag as written in YAML: ``!!python/object`` rather than its full URI."""
    return "!!" + tag[len(_TAG):] if tag.startswith(_TAG) else tag


def is_merge_key(node: Node) -> bool:
    """``<<``, YAML's merge key (refused by the format: it hides where values come from)."""
    return node.tag == _TAG + "merge"


def yaml_bool(node: ScalarNode) -> bool:
    """A scalar of kind 'bool' as YAML 1.1 reads it (`true`, `on`, `yes`, ...)."""
    return bool(_CONSTRUCTOR.construct_yaml_bool(node))


def yaml_int(node: ScalarNode) -> int:
    """A scalar of kind 'int' (`0x1f`, `1_000`, ...)."""
    return _CONSTRUCTOR.construct_yaml_int(node)


def yaml_float(node: ScalarNode) -> float:
    """A scalar of kind 'float' (`1e3`, `.inf`, ...)."""
    return _CONSTRUCTOR.construct_yaml_float(node)
