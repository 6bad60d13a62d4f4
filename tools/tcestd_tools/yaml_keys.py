"""A YAML file's keys by their section path, and edits of exactly one key's line.

A path is the tuple of mapping keys from the top of the document to the key (a list item's
index stands for the item): ("estimators", "torque", "model"). The text is parsed with yaml
to learn where each key and its value lie; an edit replaces the value's characters on the
key's own line and leaves every other character of the file, the comments included, as it is.
"""
import re

import yaml


class Entry:
    """One mapping key: its path, its line (0-based) and the yaml nodes of key and value."""

    def __init__(self, path, key, value):
        self.path, self.key, self.value = path, key, value
        self.line = key.start_mark.line

    def dotted(self):
        return ".".join(str(p) for p in self.path)

    def is_leaf(self):
        """A value on the key's own line: a scalar or a flow list or mapping."""
        v = self.value
        if isinstance(v, yaml.ScalarNode):
            return v.start_mark.line == self.line or v.value == ""
        return v.flow_style and v.start_mark.line == self.line


def entries(text):
    """Every mapping key of the document, in document order."""
    out = []

    def walk(node, path):
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                out.append(Entry(path + (k.value,), k, v))
                walk(v, path + (k.value,))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                walk(item, path + (i,))

    walk(yaml.compose(text, Loader=yaml.SafeLoader), ())
    return out


def split(spec):
    """"a.b.c" as a path ("a", "b", "c")."""
    return tuple(spec.split("."))


def find(text, spec, scope=(), where="the configuration"):
    """The one entry below `scope` whose path ends with `spec` ("model", or "torque.model" for
    a key that occurs in several sections); LookupError when none or several do."""
    want = split(spec) if isinstance(spec, str) else tuple(spec)
    hits = [e for e in entries(text)
            if e.path[:len(scope)] == tuple(scope) and len(e.path) >= len(scope) + len(want)
            and tuple(str(p) for p in e.path[-len(want):]) == want]
    if not hits:
        raise LookupError(f"no key {'.'.join(want)} in {where}"
                          + (f" below {'.'.join(scope)}" if scope else ""))
    if len(hits) > 1:
        raise LookupError(f"key {'.'.join(want)} occurs {len(hits)} times in {where} ("
                          + ", ".join(e.dotted() for e in hits) + "): write SECTION.KEY")
    return hits[0]


def entry(text, path):
    """The entry at exactly `path`, or None."""
    path = tuple(path)
    return next((e for e in entries(text) if e.path == path), None)


def comment(text, e):
    """The comment after the value on the entry's line ("" when there is none), without '#'."""
    rest = text[e.value.end_mark.index:].split("\n", 1)[0]
    m = re.match(r"^\s*#\s?(.*)$", rest)
    return m.group(1) if m else ""


def value_text(text, e):
    """The value as it is written on the entry's line."""
    return text[e.value.start_mark.index:e.value.end_mark.index]


def _replace(text, e, value, note):
    if not e.is_leaf():
        raise LookupError(f"{e.dotted()} is a section, not a value")
    start, end = e.value.start_mark.index, e.value.end_mark.index
    if start == end:  # an empty value: written after the key's colon
        start = end = text.index(":", e.key.end_mark.index) + 1
        value = " " + value
    line_end = text.find("\n", end)
    line_end = len(text) if line_end < 0 else line_end
    if note is None:
        return text[:start] + value + text[end:]
    old = comment(text, e)
    return text[:start] + value + f"   # {note}" + (f"; {old}" if old else "") + text[line_end:]


def set_values(text, changes, note=None):
    """`text` with the value of each (path, value) replaced on its key's line. With `note`, the
    line's comment becomes "# NOTE; " followed by the comment it had."""
    by_path = {e.path: e for e in entries(text)}
    last = {tuple(path): str(value) for path, value in changes}  # a path given twice: the last
    todo = []
    for path, value in last.items():
        e = by_path.get(path)
        if e is None:
            raise LookupError(f"no key {'.'.join(str(p) for p in path)}")
        todo.append((e, value))
    for e, value in sorted(todo, key=lambda t: -t[0].value.start_mark.index):
        text = _replace(text, e, value, note)
    return text


def set_value(text, path, value, note=None):
    return set_values(text, [(path, value)], note)


def insert_after(text, path, key, value, note=None):
    """`text` with `key: value` written on a line of its own after the line of the entry at
    `path`, at that entry's indentation (a key the file leaves to its default)."""
    e = entry(text, path)
    if e is None or not e.is_leaf():
        raise LookupError(f"no value {'.'.join(str(p) for p in path)}")
    at = text.find("\n", e.value.end_mark.index)
    at = len(text) if at < 0 else at
    indent = " " * e.key.start_mark.column
    return text[:at] + f"\n{indent}{key}: {value}" + (f"   # {note}" if note else "") + text[at:]


def marked(text, pattern):
    """(path, value as written) of every value whose line's comment matches `pattern`."""
    return [(e.path, value_text(text, e)) for e in entries(text)
            if e.is_leaf() and re.search(pattern, comment(text, e))]


def lookup(data, path, default=None):
    """The value at `path` in parsed YAML data, or `default`."""
    for p in path:
        if not isinstance(data, (dict, list)):
            return default
        try:
            data = data[p]
        except (KeyError, IndexError, TypeError):
            return default
    return data
