"""Lazy package attributes (PEP 562) for the application's package ``__init__`` files:
``lightsail --version`` and a command's start-up load only what they use (issue 16)."""

import importlib
import sys
import types

__all__ = ["lazy_api"]


def lazy_api(package: str, api: dict):
    """Module ``__getattr__`` and ``__dir__`` for ``package`` resolving ``api`` (name ->
    submodule) on first use, and a module class that keeps a same-named API function
    (``lightsail.launch``) when its submodule is imported: the import system sets the
    submodule as a package attribute, which an eager ``from ... import`` used to
    overwrite."""
    module = sys.modules[package]

    def __getattr__(name):
        if name in api:
            value = getattr(importlib.import_module(f"{package}.{api[name]}"), name)
            module.__dict__[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(module.__dict__) | set(api))

    class _Package(types.ModuleType):
        def __setattr__(self, name, value):
            if isinstance(value, types.ModuleType) and api.get(name) == name:
                self.__dict__.pop(name, None)  # resolved again by __getattr__ (the function)
                return
            super().__setattr__(name, value)

    module.__class__ = _Package
    return __getattr__, __dir__
