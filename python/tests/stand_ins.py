"""Stand-ins for habitat-sim's compiled modules (habitat_sim, magnum, corrade), which habitat-lab
imports at import time: any attribute is a dummy class. Only for importing habitat-lab without
habitat-sim; nothing here simulates anything."""
import importlib.abc, importlib.machinery, sys, types

class _Anything(type):
    def __getattr__(cls, name):
        return _Anything(name, (), {})
    def __call__(cls, *a, **k):
        return _Anything(cls.__name__, (), {})
    def __getitem__(cls, k):
        return cls
    def __or__(cls, o):
        return cls
    __ror__ = __or__
    def __iter__(cls):
        return iter(())

class _Module(types.ModuleType):
    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return _Anything(name, (), {})

class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    roots = ("habitat_sim", "magnum", "corrade")
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in self.roots:
            return importlib.machinery.ModuleSpec(name, self, is_package=True)
    def create_module(self, spec):
        m = _Module(spec.name)
        m.__path__ = []
        return m
    def exec_module(self, m):
        pass

sys.meta_path.insert(0, _Finder())
