"""Frozen result records, without dataclasses: importing dataclasses costs
about 10 ms, most of what a command-line search may spend starting up.

A subclass lists FIELDS as (name, default) pairs (REQUIRED: no default);
a subclass of a record extends its base's fields.  Records compare equal
when their class and values are equal, hash by value, refuse assignment,
and print like a dataclass.  The fields are slots (RecordType adds them
from FIELDS): a record is smaller and quicker to make than one with a
__dict__, which counts where the C core makes a record per item of a batch.
"""
REQUIRED = object()


class RecordType(type):
    """Gives each record class the slots of the fields it adds."""
    def __new__(mcs, name, bases, namespace, **kwargs):
        namespace["__slots__"] = tuple(field for field, _ in namespace.get("FIELDS", ()))
        return super().__new__(mcs, name, bases, namespace, **kwargs)


class Record(metaclass=RecordType):
    FIELDS = ()
    _fields = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        cls._fields = cls.__base__._fields + tuple(cls.__dict__.get("FIELDS", ()))

    def __init__(self, *args, **kwargs):
        names = [name for name, _ in self._fields]
        if len(args) > len(names):
            raise TypeError(f"{type(self).__name__} takes {len(names)} values, got {len(args)}")
        values = dict(zip(names, args))
        for name in kwargs:
            if name not in names or name in values:
                raise TypeError(f"{type(self).__name__}: unexpected or repeated field {name!r}")
        values.update(kwargs)
        for name, default in self._fields:
            if name not in values:
                if default is REQUIRED:
                    raise TypeError(f"{type(self).__name__}: missing field {name!r}")
                values[name] = default
            object.__setattr__(self, name, values[name])

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is frozen: cannot set {name!r}")

    def __delattr__(self, name):
        raise AttributeError(f"{type(self).__name__} is frozen: cannot delete {name!r}")

    def __reduce__(self):
        # copy and pickle rebuild through __init__: restoring slots would
        # go through the refused __setattr__
        return type(self), self._values()

    def _values(self):
        return tuple(getattr(self, name) for name, _ in self._fields)

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        return self._values() == other._values()

    def __hash__(self):
        return hash(self._values())

    def __repr__(self):
        inner = ", ".join(f"{name}={getattr(self, name)!r}" for name, _ in self._fields)
        return f"{type(self).__name__}({inner})"
