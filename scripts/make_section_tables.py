"""Generate the shipped section polars ``src/tailglide/aero/data/sections_naca4.nc``.

Needs NeuralFoil and AeroSandbox (``pip install "tailglide[neuralfoil]"``, or a separate
environment with ``neuralfoil aerosandbox numpy xarray h5netcdf h5py``: h5netcdf >= 1.8 no longer
pulls in h5py); the package itself never does. Run from anywhere::

    python scripts/make_section_tables.py [--transition free|turbulent] [--airfoils 0012 2412 ...] [--output PATH]

``--transition free`` (the default) writes ``sections_naca4.nc`` (free transition, Ncrit 9);
``--transition turbulent`` writes ``sections_naca4_turbulent.nc`` (trips at
``tailglide.aero.sections.TURBULENT_XTR`` = x/c 0.05 on both surfaces).

Grid (``tailglide.aero.sections.ALPHA_DEG`` / ``LOG10_RE``): alpha -180..180 deg in 0.5 deg steps
(721 points, the full circle, so the loader wraps any angle into it), log10 Re 4.5..6.75 in
0.125 steps (19 points, 3.2e4..5.6e6); NeuralFoil's largest network ("xxxlarge"). The twelve
default sections take about 30 s on two cores and store in under 1 MB (float32, zlib).

When ``tailglide`` cannot be imported in the running environment (not installed, or its run-time
dependencies missing) the modules are taken from the checkout's ``src``:
``tailglide.aero.sections`` and ``tailglide.geometry.naca`` need only numpy and xarray.

The computation itself is :func:`tailglide.aero.sections.generate_polars`, the same code that
builds a polar on demand for a section that is not shipped. Geometry: the project's
:class:`~tailglide.geometry.naca.Naca4` coordinates (closed trailing edge), not AeroSandbox's NACA
generator (open trailing edge, 0.25 % chord thick), so the polar belongs to exactly the shape the
rest of the model (panel method, clearances, plots) uses, and to the shape the XFOIL reference in
``tests/data`` was run on.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
import types
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _import_sections():
    """``tailglide.aero.sections``; from the checkout's ``src`` if the package (or one of its
    run-time dependencies such as numba or pydantic) is missing in this environment. In that case
    the package ``__init__`` modules are bypassed: the modules needed here import only numpy and
    xarray."""
    try:
        from tailglide.aero import sections

        return sections
    except ImportError:
        pass
    for name in [m for m in sys.modules if m == "tailglide" or m.startswith("tailglide.")]:
        del sys.modules[name]
    src = ROOT / "src" / "tailglide"
    for name, folder in (("tailglide", src), ("tailglide.aero", src / "aero"),
                         ("tailglide.geometry", src / "geometry")):
        module = types.ModuleType(name)
        module.__path__ = [str(folder)]
        sys.modules[name] = module
    return importlib.import_module("tailglide.aero.sections")


sections = _import_sections()

AIRFOILS = ("0006", "0008", "0009", "0010", "0012", "0015", "0018", "0021",
            "2412", "2415", "4412", "4415")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--airfoils", nargs="+", default=list(AIRFOILS), help="NACA 4-digit codes")
    parser.add_argument("--transition", choices=sections.TRANSITIONS, default="free")
    parser.add_argument("--output", type=Path, default=None, help="default: the shipped file of --transition")
    parser.add_argument("--model-size", default=sections.MODEL_SIZE)
    args = parser.parse_args(argv)
    if not sections._neuralfoil_available():
        print('needs neuralfoil and aerosandbox: pip install "tailglide[neuralfoil]"', file=sys.stderr)
        return 1

    t0 = time.perf_counter()
    args.output = args.output or sections.DATA_FILES[args.transition]
    ds = sections.generate_polars(args.airfoils, model_size=args.model_size, transition=args.transition)
    elapsed = time.perf_counter() - t0
    ds.attrs["generated_by"] = "scripts/make_section_tables.py"
    ds.attrs["generation_time_s"] = round(elapsed, 1)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.output.with_suffix(".tmp")
    sections.write_polars(ds, tmp)
    tmp.replace(args.output)
    size = args.output.stat().st_size
    print(f"{args.output}: {len(ds.airfoil)} airfoils x {ds.sizes['reynolds']} Reynolds numbers x "
          f"{ds.sizes['alpha']} angles, {size / 1e6:.2f} MB, {elapsed:.1f} s ({ds.attrs['source']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
