"""FMPy's FMU classes with their FMI function prototypes derived once per process.

When FMPy loads an FMU's library (``FMU2Slave(...)``, ``FMU3Slave(...)``), its ``_loadFunctions``
derives the ctypes prototype (argument and result types) of every FMI function from the Python
signature of the class's wrapper, with ``inspect``: about 2.5 ms per FMU here, most of a native
FMU's loading and a third of a whole native closed-loop run. The prototypes depend on the class
alone, so :func:`memoized` lets FMPy derive them for the first library and applies the same ones to
every later library: the functions, their names and types are FMPy's, unchanged.
"""

from __future__ import annotations

__all__ = ["memoized"]


def memoized(fmpy_class: type) -> type:
    """A subclass of ``fmpy_class`` (``FMU2Slave``, ``FMU3Slave``) whose libraries get the
    prototypes FMPy derived for the first one loaded in this process.

    Parameters
    ----------
    fmpy_class : type
        FMPy's ``FMU2Slave`` or ``FMU3Slave``.
    """

    class Memoized(fmpy_class):
        _prototypes: dict | None = None  # FMI function name -> (argnames, argtypes, restype)

        def _loadFunctions(self) -> None:
            known = type(self)._prototypes
            if known is None:
                super()._loadFunctions()
                type(self)._prototypes = {name: (f.argnames, f.argtypes, f.restype)
                                          for name, f in self._functions.items()}
                return
            for name, (argnames, argtypes, restype) in known.items():
                function = getattr(self.dll, name)  # a missing function fails as in FMPy
                function.argnames, function.argtypes, function.restype = argnames, argtypes, restype
                self._functions[name] = function

    Memoized.__name__ = Memoized.__qualname__ = fmpy_class.__name__  # FMPy reads the class name's prefix
    return Memoized
