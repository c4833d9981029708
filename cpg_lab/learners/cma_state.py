"""A cma optimiser's state as plain data, and back onto one built afresh (docs/cpg_and_learner.md).

`snapshot(es)` walks a `cma.CMAEvolutionStrategy`'s attributes into plain data — None, bools,
numbers, strings, numpy arrays and scalars, lists, and dicts with string keys: what a checkpoint
holds (cpg_lab/app/outputs.py) — and `restore(es, data)` writes them onto an optimiser made by the
same constructor call. Loading imports nothing and runs no code the data chooses:

- what the constructor derives from the options is the fresh optimiser's own, never read from the
  data: `opts`, `inopts`, `inputargs` and `logger` (cma evaluates option strings; a logger writes
  files), and every function or class among the attributes (saved by name only, which must be the
  name of the fresh optimiser's own at that place);
- the only objects made are instances of the cma package's classes and of the caller's `own`
  classes, created empty by their base's `__new__` (object, dict or list) and given back their
  attributes; where the fresh optimiser has an instance of the same class at the same place, it is
  filled in place;
- a numpy RandomState gets its saved state (`set_state`);
- cma's SolutionDict archives key each solution by `hash()` of its bytes, which differs from one
  Python process to the next (PYTHONHASHSEED): their entries are saved with their solutions and
  keyed again on restore;
- an object reached twice (`es.C` is `es.sm.C`) is saved once and referenced, and restored as one.

A value of any other kind (a bound method, an object with __slots__, an object array) raises
NotData when saved: the learner then saves no snapshot, and loading replays the history instead.
"""
from __future__ import annotations

import sys
import types
from typing import Any

import numpy as np

FRESH = ("opts", "inopts", "inputargs", "logger")  # the constructor's, from the options: never restored
_PRIMITIVE = (type(None), bool, int, float, str)
_FUNCTIONS = (type, types.FunctionType, types.BuiltinFunctionType, np.ufunc)
_MISSING = object()


class NotData(TypeError):
    """A value snapshot() cannot save as data."""


def _solution_dict() -> type:
    from cma.utilities.utils import SolutionDict
    return SolutionDict


def _is_cma_module(name: str) -> bool:
    return name == "cma" or name.startswith("cma.")


def _class_name(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def _callable_name(value: Any) -> str:
    return f"{getattr(value, '__module__', None)}.{getattr(value, '__qualname__', type(value).__qualname__)}"


def _cma_class(name: str) -> type | None:
    """The class a snapshot names ("module:qualname"), if it is one of the cma package's that this
    module makes, in a module already imported (None otherwise)."""
    module, _, qualname = name.partition(":")
    found: Any = sys.modules.get(module) if _is_cma_module(module) else None
    for part in qualname.split(".") if found is not None else ():
        found = getattr(found, part, None)
    return found if isinstance(found, type) and found.__module__ == module and _base(found) is not None else None


def _base(cls: type) -> type | None:
    """The builtin base an empty instance of cls is made with (None: not one this module makes)."""
    for base in (dict, list):
        if issubclass(cls, base):
            return base
    if any(c.__dict__.get("__slots__") for c in cls.__mro__ if c is not object):
        return None
    builtin = [c for c in cls.__mro__ if c.__module__ == "builtins" and c is not object]
    return object if not builtin else None


class _Saver:
    def __init__(self, es: Any, own: tuple[type, ...]) -> None:
        self.fresh = {id(getattr(es, name)): name for name in FRESH if hasattr(es, name)}
        self.own = own
        self.memo: dict[int, int] = {}
        self.solution_dict = _solution_dict()

    def _register(self, value: Any) -> None:
        self.memo[id(value)] = len(self.memo)

    def value(self, v: Any) -> Any:
        if type(v) in _PRIMITIVE or isinstance(v, np.generic):
            return v
        if id(v) in self.fresh:
            return {"fresh": self.fresh[id(v)]}
        if id(v) in self.memo:
            return {"ref": self.memo[id(v)]}
        if isinstance(v, np.ndarray):
            if v.dtype.hasobject or type(v) is not np.ndarray:
                raise NotData(f"an array of {type(v).__name__}, dtype {v.dtype}")
            self._register(v)
            return v.copy(order="K")  # as laid out (the result of a product depends on it); cma updates some in place
        if type(v) is list:
            self._register(v)
            return [self.value(x) for x in v]
        if type(v) is tuple:
            out = {"tuple": [self.value(x) for x in v]}
            self._register(v)  # after its items, as restore registers it
            return out
        if type(v) is dict:
            self._register(v)
            return {"dict": [[self.value(k), self.value(x)] for k, x in v.items()]}
        if type(v) is np.random.RandomState:
            self._register(v)
            return {"random_state": v.get_state(legacy=False)}
        cls = type(v)
        if (_is_cma_module(cls.__module__) or cls in self.own) and not isinstance(v, _FUNCTIONS):
            return self.instance(v)
        if isinstance(v, _FUNCTIONS) or (callable(v) and not isinstance(v, types.MethodType)):
            return {"callable": _callable_name(v)}
        raise NotData(f"a {cls.__module__}.{cls.__qualname__}")

    def instance(self, v: Any) -> dict:
        cls = type(v)
        if cls not in self.own and _cma_class(_class_name(cls)) is not cls:
            raise NotData(f"a {_class_name(cls)} (not found by its name, with slots or a builtin base)")
        self._register(v)
        attrs = dict(vars(v))
        node: dict[str, Any] = {"object": _class_name(cls)}
        if isinstance(v, self.solution_dict):
            node["entries"] = self.entries(v)
            for name in ("data", "_unhashed_keys", "data_with_same_key"):
                attrs.pop(name)
        node["attrs"] = {name: self.value(x) for name, x in attrs.items()}
        if isinstance(v, dict):
            node["items"] = [[self.value(k), self.value(x)] for k, x in dict.items(v)]
        elif isinstance(v, list):
            node["items"] = [self.value(x) for x in list.__iter__(v)]
        return node

    def entries(self, d: Any) -> list:
        """A SolutionDict's entries in order: [value, its solution, the values stacked under the same key]."""
        if set(d._unhashed_keys) != set(d.data) or not set(d.data_with_same_key) <= set(d.data):
            raise NotData("a SolutionDict whose keys are not those of its solutions")
        return [[self.value(d.data[k]), self.value(d._unhashed_keys[k]),
                 self.value(d.data_with_same_key[k]) if k in d.data_with_same_key else None] for k in d.data]


class _Loader:
    def __init__(self, es: Any, own: tuple[type, ...]) -> None:
        self.fresh = {name: getattr(es, name) for name in FRESH if hasattr(es, name)}
        self.own = {_class_name(c): c for c in own}
        self.memo: list[Any] = []
        self.claimed: set[int] = set()
        self.solution_dict = _solution_dict()

    def cls(self, name: str) -> type:
        found = self.own.get(name) or _cma_class(name)
        if found is None:
            raise ValueError(f"the snapshot names {name!r}, not a class of the cma package")
        return found

    def value(self, node: Any, fresh: Any = _MISSING) -> Any:
        if type(node) in _PRIMITIVE or isinstance(node, np.generic):
            return node
        if isinstance(node, np.ndarray):
            self.memo.append(node.copy(order="K"))  # the data stays as it was when the optimiser moves on
            return self.memo[-1]
        if isinstance(node, list):
            out: list = []
            self.memo.append(out)
            out.extend(self.value(x) for x in node)
            return out
        kinds = [k for k in ("ref", "fresh", "tuple", "dict", "random_state", "object", "callable") if k in node]
        if len(kinds) != 1:
            raise ValueError(f"a damaged snapshot: a node with the keys {sorted(node)}")
        kind = kinds[0]
        if kind == "ref":
            return self.memo[node["ref"]]
        if kind == "fresh":
            return self.fresh[node["fresh"]]
        if kind == "tuple":
            out_t = tuple(self.value(x) for x in node["tuple"])
            self.memo.append(out_t)
            return out_t
        if kind == "dict":
            out_d: dict = {}
            self.memo.append(out_d)
            for k, x in node["dict"]:
                out_d[self.value(k)] = self.value(x)
            return out_d
        if kind == "random_state":
            rs = fresh if type(fresh) is np.random.RandomState and self.claim(fresh) else np.random.RandomState(0)
            self.memo.append(rs)
            rs.set_state(node["random_state"])
            return rs
        if kind == "callable":
            if fresh is _MISSING or _callable_name(fresh) != node["callable"]:
                raise ValueError(f"the snapshot names the function {node['callable']} where this cma has "
                                 f"{'none' if fresh is _MISSING else _callable_name(fresh)}")
            return fresh
        return self.instance(node, fresh)

    def claim(self, fresh: Any) -> bool:
        """Whether `fresh` is still free to be filled in place (each fresh object is filled once)."""
        if id(fresh) in self.claimed:
            return False
        self.claimed.add(id(fresh))
        return True

    def instance(self, node: dict, fresh: Any) -> Any:
        cls = self.cls(node["object"])
        obj = fresh if type(fresh) is cls and self.claim(fresh) else _base(cls).__new__(cls)
        self.memo.append(obj)
        before = vars(obj).copy()
        entries = self.entries(obj, node["entries"]) if isinstance(obj, self.solution_dict) else {}
        attrs = {name: self.value(x, before.get(name, _MISSING)) for name, x in node["attrs"].items()}
        attrs.update(entries)
        vars(obj).clear()
        vars(obj).update(attrs)
        if isinstance(obj, dict):
            items = [(self.value(k), self.value(x)) for k, x in node["items"]]
            dict.clear(obj)
            dict.update(obj, items)
        elif isinstance(obj, list):
            list.__setitem__(obj, slice(None), [self.value(x) for x in node["items"]])
        return obj

    def entries(self, d: Any, entries: list) -> dict:
        """A SolutionDict's data attributes, each solution keyed by this process's hash (its `key`)."""
        data: dict = {}
        solutions: dict = {}
        stacks: dict = {}
        for value, solution, stacked in entries:
            value, solution = self.value(value), self.value(solution)
            key = d.key(solution)
            data[key], solutions[key] = value, solution
            if stacked is not None:
                stacks[key] = self.value(stacked)
        return {"data": data, "_unhashed_keys": solutions, "data_with_same_key": stacks}


def snapshot(es: Any, own: tuple[type, ...] = ()) -> dict:
    """es's attributes as plain data (module doc); NotData if one cannot be."""
    return _Saver(es, own).instance(es)


def restore(es: Any, data: dict, own: tuple[type, ...] = ()) -> None:
    """Write a snapshot() onto `es`, an optimiser freshly made by the constructor call that made the
    saved one; ValueError if the snapshot does not fit it (KeyError, TypeError: if it is damaged)."""
    loader = _Loader(es, own)
    if loader.cls(data["object"]) is not type(es):
        raise ValueError(f"the snapshot is of a {data['object']}, not of a {_class_name(type(es))}")
    loader.instance(data, es)
