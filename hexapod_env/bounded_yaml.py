"""YAML from files the user may not have written (tuned baselines, sweep files, configs), read
with its size bounded before anything is built.

``yaml.safe_load`` builds data only, but two small documents still hurt: an *alias bomb*
(``a: &a [1, 1]``, ``b: &b [*a, *a]``, ... nine levels, 1.6 KB) is a few shared lists in memory
that become 10^9 values as soon as anything walks them (``json.dumps`` of an evaluation's
metrics), and a few thousand nested ``[`` exhaust Python's recursion while the document is
composed. :func:`load_yaml` composes the document with a ``SafeLoader`` that counts, before
a Python object exists, the nesting depth and the number of nodes the document has *with every
alias expanded*, and refuses a document beyond either bound (or with an alias inside its own
anchor) with :class:`YamlLimitError`, a ``yaml.YAMLError``: callers that catch YAML errors
report it as they report a syntax error.
"""

from __future__ import annotations

import yaml

__all__ = ["MAX_DEPTH", "MAX_NODES", "YamlLimitError", "load_yaml"]

MAX_DEPTH = 32  # nesting levels (the project's files use fewer than 8)
MAX_NODES = 100_000  # scalars, sequences and mappings, aliases expanded


class YamlLimitError(yaml.YAMLError):
    """A YAML document nested too deeply or too large once its aliases are expanded."""


class _BoundedLoader(yaml.SafeLoader):
    max_depth = MAX_DEPTH
    max_nodes = MAX_NODES

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._sizes: dict[int, int] = {}  # id(node) -> its node count, aliases expanded

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            mark = self.peek_event().start_mark
            node = super().compose_node(parent, index)  # the anchor's node, not a copy
            if id(node) not in self._sizes:
                raise YamlLimitError(f"an alias refers to its own anchor{mark}")
            return node
        self._depth += 1
        if self._depth > self.max_depth:
            mark = self.peek_event().start_mark
            raise YamlLimitError(f"nested deeper than {self.max_depth} levels{mark}")
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        else:
            children = []
        size = 1 + sum(self._sizes[id(child)] for child in children)
        if size > self.max_nodes:
            raise YamlLimitError(
                f"holds more than {self.max_nodes} values once its aliases are expanded"
                f"{node.start_mark}"
            )
        self._sizes[id(node)] = size
        return node


def load_yaml(text: str, max_depth: int = MAX_DEPTH, max_nodes: int = MAX_NODES):
    """``yaml.safe_load(text)`` with the document's depth and its node count (aliases expanded)
    bounded before it is built; :class:`YamlLimitError` beyond them."""
    loader_class = type(
        "_Loader", (_BoundedLoader,), {"max_depth": max_depth, "max_nodes": max_nodes}
    )
    loader = loader_class(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()
