"""phasefit: judge lyotropic intermediate phases against the S'-S'' and H'-T minimal surfaces.

The public API:

* :func:`compute_member` - exact geometry of one family member (c/a, vertex ordinates,
  area, σ, φ);
* :func:`load_table` - the shipped family tables with spline interpolants;
* :func:`landmarks`, :func:`omega0_for_c_over_a` - the family landmarks and the inverse map;
* :func:`get_family` - family metadata from any accepted name;
* :func:`cubic_geometry` - exact geometry of the cubic P, D and G surfaces (A₀, χ, genus, σ,
  φ); :func:`get_surface` - a family or a cubic surface from any accepted name.

The subsystems are subpackages, each entered through its ``__init__`` names, with imports
pointing one way down (docs/ARCHITECTURE.md): :mod:`phasefit.cli` -> :mod:`phasefit.report`
-> :mod:`phasefit.inference` -> :mod:`phasefit.mesh` -> :mod:`phasefit.minimal` -> the basics
(:mod:`phasefit.families`, :mod:`phasefit.errors`).
"""

# Every public name is loaded on first use (PEP 562), so that ``import phasefit``, which every
# ``phasefit`` command runs before the command itself can turn Ctrl-C into one line, executes
# no import at all; ``from phasefit import compute_member`` works as before.
_PUBLIC = {
    "__version__": "_version",
    "PhasefitError": "errors", "UnknownFamilyError": "errors", "OutOfRangeError": "errors",
    "DataFormatError": "errors",
    "FAMILIES": "families", "Family": "families", "get_family": "families",
    "CUBIC_SURFACES": "families", "CubicSurface": "families", "get_surface": "families",
    **dict.fromkeys(("QUANTITIES", "MemberGeometry", "compute_member", "Landmarks",
                     "landmarks", "omega0_for_c_over_a", "GeometryTable", "build_table",
                     "load_table", "CubicGeometry", "cubic_geometry"), "minimal"),
}
#: The modules ``import phasefit`` used to load, still reachable as attributes.
_MODULES = ("minimal", "errors", "families", "_version")

__all__ = [
    "__version__", "PhasefitError", "UnknownFamilyError", "OutOfRangeError", "DataFormatError",
    "FAMILIES", "Family", "get_family", "QUANTITIES", "MemberGeometry", "compute_member",
    "Landmarks", "landmarks", "omega0_for_c_over_a", "GeometryTable", "build_table", "load_table",
    "CUBIC_SURFACES", "CubicSurface", "get_surface", "CubicGeometry", "cubic_geometry",
]


def __getattr__(name):
    import importlib

    if name in _PUBLIC:
        value = getattr(importlib.import_module(f"{__name__}.{_PUBLIC[name]}"), name)
        globals()[name] = value           # looked up once
        return value
    if name in _MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
